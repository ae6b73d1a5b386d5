#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "flockmap/plot/figure.hpp"

namespace flockmap::plot {

/// One variant of a comparison (a row of compare.csv).
struct CompareRow {
  std::string variant;
  double rmse = 0.0;
  double max_error = 0.0;
  double coverage = 0.0;
};

/// STEM.png and STEM.svg: RMSE, max error and coverage of each variant as bars, one panel per
/// measure, each bar labelled with its value; `subtitle` names the run.
Picture write_compare_figure(const std::vector<CompareRow>& rows, const std::string& subtitle,
                             const std::filesystem::path& stem);

}  // namespace flockmap::plot
