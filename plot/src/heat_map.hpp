#pragma once
// Heat maps over the grid and their colour bars (private).

#include <string>
#include <vector>

#include <cairo.h>

#include "axes.hpp"
#include "flockmap/core/grid.hpp"
#include "flockmap/plot/colour_map.hpp"

namespace flockmap::plot {

/// Values lo .. hi onto viridis; `fade` mixes the colour towards white (0 = none), to draw
/// lines over a map.
struct ColourScale {
  double lo = 0.0, hi = 1.0;
  double fade = 0.0;
  Rgb at(double v) const;
};

/// The range of the finite values of every vector (lo < hi always: a constant range is
/// widened); [0, 1] if there are none.
ColourScale finite_range(const std::vector<const std::vector<double>*>& values);

/// Fills each cell of `grid` (a square of one spacing about its centre) with the colour of
/// its value, and cells whose value is NaN with a light grey hatch ("unknown").
void draw_heat_map(cairo_t* cr, const Axes& axes, const core::Grid& grid,
                   const std::vector<double>& values, const ColourScale& scale);

/// The hatch unknown cells are drawn with, filling `r`.
void draw_unknown_swatch(cairo_t* cr, const Rect& r);

/// A vertical colour bar filling `bar`, ticks and labels on its right, `label` upright right
/// of them. Returns the right edge of what it drew.
double draw_colour_bar(cairo_t* cr, const Rect& bar, const ColourScale& scale,
                       const std::string& label);
/// The width right of the bar that draw_colour_bar needs for labels of this scale.
double colour_bar_label_room(cairo_t* cr, const ColourScale& scale, double bar_height);

}  // namespace flockmap::plot
