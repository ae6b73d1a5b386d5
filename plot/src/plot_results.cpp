#include "flockmap/plot/plot_results.hpp"

#include "flockmap/plot/error_figure.hpp"
#include "flockmap/plot/maps_figure.hpp"
#include "flockmap/plot/tracking_figure.hpp"
#include "flockmap/plot/trajectories_figure.hpp"

namespace flockmap::plot {

std::vector<Picture> plot_results(const std::filesystem::path& dir) {
  return plot_results(read_results(dir), dir);
}

std::vector<Picture> plot_results(const ResultsData& data, const std::filesystem::path& dir) {
  return {write_maps_figure(data, dir / kResultsPictures[0]),
          write_trajectories_figure(data, dir / kResultsPictures[1]),
          write_error_figure(data, dir / kResultsPictures[2]),
          write_tracking_figure(data, dir / kResultsPictures[3])};
}

}  // namespace flockmap::plot
