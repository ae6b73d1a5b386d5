#pragma once

#include <filesystem>
#include <vector>

#include "flockmap/plot/figure.hpp"
#include "flockmap/plot/results_data.hpp"

namespace flockmap::plot {

/// The pictures of a results folder, in the order plot_results returns them; each is written
/// as NAME.png and NAME.svg.
inline constexpr const char* kResultsPictures[] = {"maps", "trajectories", "error", "tracking"};

/// Reads the results folder `dir` and writes every picture of kResultsPictures into it.
/// Throws ResultsError if a file of the folder is missing or malformed (nothing is drawn
/// then), std::runtime_error if a picture cannot be written.
std::vector<Picture> plot_results(const std::filesystem::path& dir);
/// The same from data already read, into `dir`.
std::vector<Picture> plot_results(const ResultsData& data, const std::filesystem::path& dir);

}  // namespace flockmap::plot
