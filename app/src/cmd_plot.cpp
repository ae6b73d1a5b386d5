// `flockmap plot DIR`: the pictures of a results folder (maps, trajectories, error, tracking).
#include <chrono>
#include <iostream>
#include <memory>
#include <string>

#include <fmt/format.h>

#include "flockmap/app/command.hpp"
#include "flockmap/runtime/options.hpp"
#include "flockmap/plot/plot_results.hpp"
#include "flockmap/plot/results_error.hpp"

namespace flockmap::app {

using namespace flockmap::runtime;  // options, exit statuses, process set-up

namespace {
struct PlotOptions {
  std::string dir;
  bool quiet = false;
};
}  // namespace

Action add_plot_command(CLI::App& app) {
  auto opts = std::make_shared<PlotOptions>();
  CLI::App* cmd = app.add_subcommand(
      "plot", "draw the pictures of a results folder, as PNG and SVG, into that folder");
  cmd->add_option("DIR", opts->dir, "results folder (written by flockmap sim)")->required();
  cmd->add_flag("--quiet", opts->quiet, "print nothing but errors");

  return [cmd, opts]() -> int {
    if (!cmd->parsed()) return -1;
    const auto start = std::chrono::steady_clock::now();
    std::vector<plot::Picture> pictures;
    try {
      pictures = plot::plot_results(opts->dir);
    } catch (const plot::ResultsError& e) {
      throw scenario::ScenarioError("command line", "DIR", e.what());
    }
    const std::chrono::duration<double> took = std::chrono::steady_clock::now() - start;
    if (!opts->quiet) {
      std::cout << fmt::format(
          "flockmap plot: {} pictures ({}, each .png and .svg) in {} ({:.2f} s)\n", pictures.size(),
          fmt::join(plot::kResultsPictures, ", "), opts->dir, took.count());
    }
    return kExitOk;
  };
}

}  // namespace flockmap::app
