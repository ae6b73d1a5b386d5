// `flockmap`: the user's entry point (sim; run, plot and compare come with later issues).
#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <string>
#include <system_error>

#include <fmt/format.h>
#include <unistd.h>

#include "flockmap/app/options.hpp"
#include "flockmap/sim/swarm.hpp"

namespace {

using namespace flockmap;

std::string default_out_dir(const scenario::Scenario& s, const char* mode) {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  localtime_r(&now, &tm);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", &tm);
  return fmt::format("results/{}-{}-{}", s.name, mode, stamp);
}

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

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"flockmap: map a scalar field with a swarm of mobile sensors", "flockmap"};
  app.require_subcommand(1);

  app::ScenarioOptions sim_opts;
  std::string sim_out;
  bool quiet = false;
  CLI::App* sim = app.add_subcommand("sim", "run the whole swarm in one process (the reference)");
  app::add_scenario_options(*sim, sim_opts);
  sim->add_option("--out", sim_out, "results folder (default: results/NAME-sim-TIMESTAMP)");
  sim->add_flag("--quiet", quiet, "print nothing but errors");

  return app::run_main(app, argc, argv, [&]() -> int {
    if (sim->parsed()) {
      const scenario::Scenario s = app::resolve_scenario(sim_opts);
      const std::string out = sim_out.empty() ? default_out_dir(s, "sim") : sim_out;
      std::error_code ec;
      std::filesystem::create_directories(out, ec);
      if (ec) throw scenario::ScenarioError("command line", "--out", out + ": " + ec.message());
      const bool tty = !quiet && isatty(STDERR_FILENO);
      const auto outcome = sim::run_sim(s, out, [&](const monitor::SeriesRow& row, core::Step total) {
        if (tty && (row.step % 100 == 0 || row.step + 1 == total)) {
          std::fprintf(stderr, "\rstep %lld/%lld  coverage %.3f  rmse %.4f   ",
                       static_cast<long long>(row.step + 1), static_cast<long long>(total),
                       row.coverage, row.rmse);
          if (row.step + 1 == total) std::fprintf(stderr, "\n");
        }
      });
      if (!quiet) print_summary(outcome, s);
      return app::kExitOk;
    }
    return app::kExitBadInput;
  });
}
