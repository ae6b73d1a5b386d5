#pragma once

#include <functional>

#include <CLI/CLI.hpp>

namespace flockmap::app {

/// A subcommand of `flockmap`: it adds its options to `app` and returns the action to run
/// when it was the one parsed. Each lives in its own file (app/src/cmd_*.cpp).
using Action = std::function<int()>;

Action add_sim_command(CLI::App& app);
Action add_run_command(CLI::App& app);
Action add_plot_command(CLI::App& app);
Action add_compare_command(CLI::App& app);

}  // namespace flockmap::app
