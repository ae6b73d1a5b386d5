#pragma once

#include <filesystem>

#include "flockmap/plot/figure.hpp"
#include "flockmap/plot/results_data.hpp"

namespace flockmap::plot {

/// STEM.png and STEM.svg: distance from the informed agents' centre of mass to the leader's
/// target against step (the paper's Fig. 4), with its mean after capture and the target's turns.
Picture write_tracking_figure(const ResultsData& data, const std::filesystem::path& stem);

}  // namespace flockmap::plot
