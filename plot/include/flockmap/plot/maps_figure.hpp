#pragma once

#include <filesystem>

#include "flockmap/core/grid.hpp"
#include "flockmap/plot/figure.hpp"
#include "flockmap/plot/results_data.hpp"

namespace flockmap::plot {

/// Where the `maps` sheet puts its four heat maps, in points. `plot` is the area the cells
/// fill (x from x_min - spacing / 2 to x_max + spacing / 2, equal scales on both axes);
/// `frame` the whole panel (title, axes, colour bar and legend).
struct MapsLayout {
  struct Panel {
    Rect plot, frame;
  };
  double width = 0.0, height = 0.0;
  Panel truth, estimate, error, confidence;
};

MapsLayout maps_layout(const core::Grid& grid);

/// The page position (points) of field position q in a panel's plotting area.
core::Vec2 to_page(const Rect& plot, const core::Grid& grid, const core::Vec2& q);

/// STEM.png and STEM.svg: truth, estimate (on one colour scale), |estimate - truth| and
/// confidence, as heat maps over the grid; unknown cells hatched grey.
Picture write_maps_figure(const ResultsData& data, const std::filesystem::path& stem);

}  // namespace flockmap::plot
