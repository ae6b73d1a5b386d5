// `flockmap compare`: the reference swarm with each fusion variant on one seed, side by side
// (the paper's Section V-C comparison).
#include <chrono>
#include <cmath>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "flockmap/app/command.hpp"
#include "flockmap/runtime/options.hpp"
#include "flockmap/plot/compare_figure.hpp"
#include "flockmap/plot/plot_results.hpp"
#include "flockmap/plot/results_data.hpp"
#include "flockmap/sim/swarm.hpp"

namespace flockmap::app {

using namespace flockmap::runtime;  // options, exit statuses, process set-up

namespace {

struct CompareOptions {
  ScenarioOptions scenario;
  std::string out;
  bool quiet = false;
  bool no_plots = false;
};

struct Variant {
  const char* name;         ///< subfolder and compare.csv key
  const char* label;        ///< in the picture
  const char* description;  ///< in compare.md
  core::WeightDesign weights;
  core::TemporalMode temporal;
};

constexpr Variant kVariants[] = {
    {"ratio", "ratio consensus", "ratio consensus, weighted temporal fusion",
     core::WeightDesign::ratio, core::TemporalMode::weighted},
    {"wd1", "weight design 1", "the paper's weight design 1, weighted temporal fusion",
     core::WeightDesign::wd1, core::TemporalMode::weighted},
    {"wd2", "weight design 2", "the paper's weight design 2, weighted temporal fusion",
     core::WeightDesign::wd2, core::TemporalMode::weighted},
    {"average", "normal average", "ratio consensus, normal-average temporal protocol",
     core::WeightDesign::ratio, core::TemporalMode::average},
};

struct Row {
  std::string name, label, description;
  double rmse = 0.0, max_error = 0.0, coverage = 0.0;
  int iterations = 0;  ///< per sensing step; 0: not applicable
};

// Max |centralised - truth| over the cells the global map has an estimate for (the cells
// centralized_rmse is taken over, ALGORITHMS.md section 11).
double centralised_max_error(const std::filesystem::path& run_dir, const scenario::Scenario& s) {
  const plot::MapData m = plot::read_map(run_dir / "map.csv", s.make_grid());
  double worst = std::nan("");
  for (std::size_t k = 0; k < m.truth.size(); ++k) {
    if (std::isfinite(m.estimate[k]) && std::isfinite(m.centralized[k])) {
      const double e = std::abs(m.centralized[k] - m.truth[k]);
      worst = std::isnan(worst) ? e : std::max(worst, e);
    }
  }
  return worst;
}

std::string number(double v) { return std::isfinite(v) ? fmt::format("{}", v) : "nan"; }

// How v compares with reference: "+55.3%", or "13.5 times" when it is far larger.
std::string relative(double v, double reference) {
  if (v >= 2.0 * reference) return fmt::format("{:.1f} times", v / reference);
  return fmt::format("{:+.2f}%", 100.0 * (v - reference) / reference);
}

std::string explanation(const std::vector<Row>& rows, const scenario::Scenario& s) {
  const Row& ratio = rows[0];
  const Row& wd1 = rows[1];
  const Row& wd2 = rows[2];
  const Row& average = rows[3];
  const Row& central = rows[4];
  const char* average_word = average.rmse > ratio.rmse ? "worse" : "no worse";
  return fmt::format(
      "The paper (Section V-C) compares its distributed map with two references: a centralised "
      "fusion of every measurement, and a \"normal average\" temporal protocol that gives each "
      "step's estimate of a cell equal weight instead of weighting it by its confidence as "
      "(27)-(29) do; it reports the distributed map as similar to the centralised one and "
      "slightly better than the normal average. Here every variant ran on seed {}, so the agents "
      "moved and measured identically and only the fusion differs. The centralised row is the "
      "best linear unbiased estimate from every measurement taken (ALGORITHMS.md section 6), "
      "over the cells the ratio run's map covers. Ratio consensus converges to the exact "
      "confidence-weighted average (8), and with the weighted temporal fusion its RMSE is {:.4f} "
      "against the centralised {:.4f} ({} relative to it). The paper's weight designs do not "
      "converge to "
      "(8) (ALGORITHMS.md section 7: design 1 tends to the plain average of the readings, design "
      "2 to a Perron-weighted one, and agents that do not observe a cell pull it towards 0); "
      "with L = {} iterations per sensing step they reach {:.4f} (weight design 1, {} the ratio "
      "RMSE) and {:.4f} (weight design 2, {}). The normal average with ratio weights gives "
      "{:.4f} ({} relative to ratio), {} than the confidence-weighted temporal fusion, as the "
      "paper found.",
      s.seed, ratio.rmse, central.rmse, relative(ratio.rmse, central.rmse), s.consensus_iterations,
      wd1.rmse, relative(wd1.rmse, ratio.rmse), wd2.rmse, relative(wd2.rmse, ratio.rmse),
      average.rmse, relative(average.rmse, ratio.rmse), average_word);
}

void write_file(const std::filesystem::path& file, const std::string& text) {
  std::ofstream f(file, std::ios::binary | std::ios::trunc);
  f << text;
  if (!f) throw std::runtime_error(file.string() + ": write failed");
}

void write_tables(const std::filesystem::path& dir, const std::vector<Row>& rows,
                  const scenario::Scenario& s, core::Step steps) {
  std::string csv = "variant,rmse,max_error,coverage,consensus_iterations\n";
  for (const auto& r : rows) {
    csv += fmt::format("{},{},{},{},{}\n", r.name, number(r.rmse), number(r.max_error),
                       number(r.coverage), r.iterations > 0 ? std::to_string(r.iterations) : "nan");
  }
  write_file(dir / "compare.csv", csv);

  std::string md = fmt::format("# flockmap compare: {}, seed {}\n\n", s.name, s.seed);
  md += fmt::format(
      "Scenario `{}` ({}): {} agents ({} informed), {} steps, a sensing step every {} steps. "
      "Each variant's results and pictures are in its own folder; `compare.png` and "
      "`compare.svg` draw this table.\n\n",
      s.name, s.source, s.agents.count, s.agents.informed, steps, s.agents.sense_every);
  md += "| variant | RMSE | max error | coverage | consensus iterations per sensing step |\n";
  md += "|---|---:|---:|---:|---:|\n";
  for (const auto& r : rows) {
    md += fmt::format("| {} (`{}`) | {:.4f} | {:.4f} | {:.1f}% | {} |\n", r.description, r.name,
                      r.rmse, r.max_error, 100.0 * r.coverage,
                      r.iterations > 0 ? std::to_string(r.iterations) : "n/a");
  }
  md += "\n" + explanation(rows, s) + "\n";
  write_file(dir / "compare.md", md);
}

}  // namespace

Action add_compare_command(CLI::App& app) {
  auto opts = std::make_shared<CompareOptions>();
  CLI::App* cmd = app.add_subcommand(
      "compare",
      "run the reference swarm with ratio consensus, weight designs 1 and 2 and the normal "
      "average on one seed, and compare them with the centralised fusion");
  add_scenario_options(*cmd, opts->scenario, false);
  cmd->add_option("--seed", opts->scenario.seed,
                  "master random seed, 0 to 2^64-1 (overrides seed)");
  cmd->add_option("--out", opts->out, "results folder (default: results/NAME-compare-TIMESTAMP)");
  cmd->add_flag("--quiet", opts->quiet, "print nothing but errors");
  cmd->add_flag("--no-plots", opts->no_plots,
                "draw only the comparison, not each variant's own pictures");

  return [cmd, opts]() -> int {
    if (!cmd->parsed()) return -1;
    const scenario::Scenario base = resolve_scenario(opts->scenario);
    const std::filesystem::path dir = prepare_out_dir(opts->out, base, "compare");
    const auto start = std::chrono::steady_clock::now();

    std::vector<Row> rows;
    std::vector<double> centralised_rmse;
    core::Step steps = 0;
    for (const Variant& v : kVariants) {
      scenario::Scenario s = base;
      scenario::Overrides ov;
      ov.weights = v.weights;
      ov.temporal = v.temporal;
      scenario::apply_overrides(s, ov);
      const auto outcome = sim::run_sim(s, dir / v.name, {});
      if (!opts->no_plots) plot::plot_results(outcome.dir);
      const auto& r = outcome.summary;
      steps = r.steps;
      rows.push_back({v.name, v.label, v.description, r.rmse, r.max_abs_error, r.coverage,
                      s.consensus_iterations});
      centralised_rmse.push_back(r.centralized_rmse);
      if (!opts->quiet) {
        std::cout << fmt::format(
            "  {:<8} rmse {:.4f}, max error {:.4f}, coverage {:.3f} ({:.2f} s)\n", v.name, r.rmse,
            r.max_abs_error, r.coverage, outcome.wall_seconds);
      }
    }
    const Row& ratio = rows.front();
    rows.push_back({"centralised", "centralised",
                    "centralised fusion of every measurement (from the ratio run's map.csv)",
                    centralised_rmse.front(), centralised_max_error(dir / "ratio", base),
                    ratio.coverage, 0});
    write_tables(dir, rows, base, steps);

    std::vector<plot::CompareRow> bars;
    for (const auto& r : rows) bars.push_back({r.label, r.rmse, r.max_error, r.coverage});
    plot::write_compare_figure(
        bars,
        fmt::format("{}: {} agents ({} informed), {} steps, every variant on seed {}", base.name,
                    base.agents.count, base.agents.informed, steps, base.seed),
        dir / "compare");

    if (!opts->quiet) {
      const std::chrono::duration<double> took = std::chrono::steady_clock::now() - start;
      std::cout << fmt::format(
          "flockmap compare: {} variants and the centralised fusion, seed {}; ratio rmse {:.4f} "
          "(centralised {:.4f}), wd1 {:.4f}, wd2 {:.4f}, average {:.4f}\n"
          "  {:.2f} s; compare.md, compare.csv, compare.png/.svg in {}\n",
          std::size(kVariants), base.seed, rows[0].rmse, rows[4].rmse, rows[1].rmse, rows[2].rmse,
          rows[3].rmse, took.count(), dir.string());
    }
    return kExitOk;
  };
}

}  // namespace flockmap::app
