// `flockmap sim`: the whole swarm in one process over the in-memory bus (the reference).
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <system_error>

#include <fmt/format.h>
#include <unistd.h>

#include "flockmap/app/command.hpp"
#include "flockmap/app/options.hpp"
#include "flockmap/sim/swarm.hpp"

namespace flockmap::app {

namespace {

void print_summary(const sim::SimOutcome& o, const scenario::Scenario& s) {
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
}

struct SimOptions {
  ScenarioOptions scenario;
  std::string out;
  bool quiet = false;
};

}  // namespace

Action add_sim_command(CLI::App& app) {
  auto opts = std::make_shared<SimOptions>();
  CLI::App* sim = app.add_subcommand("sim", "run the whole swarm in one process (the reference)");
  add_scenario_options(*sim, opts->scenario);
  sim->add_option("--out", opts->out, "results folder (default: results/NAME-sim-TIMESTAMP)");
  sim->add_flag("--quiet", opts->quiet, "print nothing but errors");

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
    if (!opts->quiet) print_summary(outcome, s);
    return kExitOk;
  };
}

}  // namespace flockmap::app
