#pragma once
// The one-line description of a run that titles its pictures (private).

#include <string>

#include "flockmap/scenario/scenario.hpp"

namespace flockmap::plot {

/// "paper: 7 agents (2 informed), ratio consensus, weighted fusion, 4449 steps"
std::string run_label(const scenario::Scenario& s, long long steps);

}  // namespace flockmap::plot
