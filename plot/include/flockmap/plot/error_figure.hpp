#pragma once

#include <filesystem>

#include "flockmap/plot/figure.hpp"
#include "flockmap/plot/results_data.hpp"

namespace flockmap::plot {

/// STEM.png and STEM.svg: RMSE of the global map (with the centralised RMSE as reference) and
/// coverage against step, in two stacked panels sharing the step axis.
Picture write_error_figure(const ResultsData& data, const std::filesystem::path& stem);

}  // namespace flockmap::plot
