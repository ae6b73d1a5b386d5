#pragma once

#include <filesystem>

#include "flockmap/plot/figure.hpp"
#include "flockmap/plot/results_data.hpp"

namespace flockmap::plot {

/// STEM.png and STEM.svg: the true field, every agent's path (thicker where informed), start
/// (circle) and end (square), the leader's target path (dashed), and sensing circles at four
/// evenly spaced steps. Paths are simplified to a fraction of a pixel, so turns are kept.
Picture write_trajectories_figure(const ResultsData& data, const std::filesystem::path& stem);

}  // namespace flockmap::plot
