#pragma once

#include <functional>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "flockmap/scenario/scenario.hpp"

namespace flockmap::app {

/// Exit statuses of every flockmap binary (SYSTEM.md).
inline constexpr int kExitOk = 0;          ///< the map was built (losses, if any, reported)
inline constexpr int kExitIncomplete = 1;  ///< the run could not complete
inline constexpr int kExitBadInput = 2;    ///< bad input; the reason is on stderr

/// The scenario options shared by every binary: --scenario, --agents, --seed, --weights,
/// --temporal (each binary adds the ones that apply).
struct ScenarioOptions {
  std::string scenario;  ///< empty: the built-in paper scenario
  std::optional<int> agents;
  std::string seed;  ///< empty: the scenario's; parsed by resolve_scenario
  std::string weights;
  std::string temporal;
};

void add_scenario_options(CLI::App& app, ScenarioOptions& o, bool with_overrides = true);

/// Loads the scenario and applies the overrides. Throws scenario::ScenarioError.
scenario::Scenario resolve_scenario(const ScenarioOptions& o);

/// The results folder to write: `out`, or results/NAME-MODE-TIMESTAMP when empty; created
/// here (with its parents). Throws scenario::ScenarioError on key --out if it cannot be.
std::string prepare_out_dir(const std::string& out, const scenario::Scenario& s, const char* mode);

/// Parses argv with CLI11 and runs `body`, mapping outcomes to exit statuses: --help 0, a
/// command-line or scenario error 2 (message on stderr, prefixed with the program name).
int run_main(CLI::App& app, int argc, char** argv, const std::function<int()>& body);

}  // namespace flockmap::app
