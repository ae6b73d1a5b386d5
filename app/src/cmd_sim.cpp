// `flockmap sim`: the whole swarm in one process over the in-memory bus (the reference).
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <system_error>

#include <fmt/format.h>
#include <unistd.h>

#include "flockmap/app/command.hpp"
#include "flockmap/runtime/options.hpp"
#include "flockmap/plot/plot_results.hpp"
#include "flockmap/sim/swarm.hpp"

namespace flockmap::app {

using namespace flockmap::runtime;  // options, exit statuses, process set-up

namespace {

/// `plot_seconds` < 0: no pictures were drawn (--no-plots).
void print_summary(const sim::SimOutcome& o, const scenario::Scenario& s, double plot_seconds) {
  const auto& r = o.summary;
  std::cout << fmt::format(
      "flockmap sim: {} agents ({} informed), {} steps, weights {}, temporal {}\n"
      "  rmse {:.4f} (centralised {:.4f}), max error {:.4f}, coverage {:.3f}\n"
      "  tracking error {:.3f} mean, {:.3f} max; flock connected {:.1f}% of steps\n"
      "  {:.2f} s; results in {}\n",
      s.agents.count, s.agents.informed, r.steps, core::to_string(s.consensus.design),
      core::to_string(s.temporal), r.rmse, r.centralized_rmse, r.max_abs_error, r.coverage,
      r.tracking_error_mean, r.tracking_error_max, 100.0 * r.connected_fraction, o.wall_seconds,
      o.dir.string());
  if (plot_seconds >= 0.0) {
    std::cout << fmt::format("  pictures {} (.png, .svg) drawn in {:.2f} s\n",
                             fmt::join(plot::kResultsPictures, ", "), plot_seconds);
  }
}

struct SimOptions {
  ScenarioOptions scenario;
  std::string out;
  bool quiet = false;
  bool no_plots = false;
};

}  // namespace

Action add_sim_command(CLI::App& app) {
  auto opts = std::make_shared<SimOptions>();
  CLI::App* sim = app.add_subcommand("sim", "run the whole swarm in one process (the reference)");
  add_scenario_options(*sim, opts->scenario);
  sim->add_option("--out", opts->out, "results folder (default: results/NAME-sim-TIMESTAMP)");
  sim->add_flag("--quiet", opts->quiet, "print nothing but errors");
  sim->add_flag("--no-plots", opts->no_plots,
                "do not draw the pictures (flockmap plot DIR draws them later)");

  return [sim, opts]() -> int {
    if (!sim->parsed()) return -1;
    const scenario::Scenario s = resolve_scenario(opts->scenario);
    const std::string out = prepare_out_dir(opts->out, s, "sim");
    const bool tty = !opts->quiet && isatty(STDERR_FILENO);
    const auto outcome = sim::run_sim(s, out, [&](const monitor::SeriesRow& row, core::Step total) {
      if (tty && (row.step % 100 == 0 || row.step + 1 == total)) {
        std::fprintf(stderr, "\rstep %lld/%lld  coverage %.3f  rmse %.4f   ",
                     static_cast<long long>(row.step + 1), static_cast<long long>(total),
                     row.coverage, row.rmse);
        if (row.step + 1 == total) std::fprintf(stderr, "\n");
      }
    });
    double plot_seconds = -1.0;
    if (!opts->no_plots) {
      const auto start = std::chrono::steady_clock::now();
      try {
        plot::plot_results(outcome.dir);
      } catch (const std::exception& e) {
        if (!opts->quiet) print_summary(outcome, s, plot_seconds);
        std::cerr << "flockmap sim: the results are written, but the pictures are not: " << e.what()
                  << "\n";
        return kExitIncomplete;
      }
      plot_seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    }
    if (!opts->quiet) print_summary(outcome, s, plot_seconds);
    return kExitOk;
  };
}

}  // namespace flockmap::app
