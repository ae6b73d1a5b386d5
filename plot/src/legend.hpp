#pragma once
// Legends: a framed list of swatches and labels (private).

#include <functional>
#include <string>
#include <vector>

#include <cairo.h>

#include "axes.hpp"
#include "canvas.hpp"

namespace flockmap::plot {

struct LegendEntry {
  std::string label;
  std::function<void(cairo_t*, const Rect& swatch)> draw_swatch;
};

LegendEntry line_entry(const std::string& label, const LineStyle& style);
LegendEntry marker_entry(const std::string& label, Marker m, const Rgb& colour, bool filled);
LegendEntry patch_entry(const std::string& label, const Rgb& colour, double alpha = 1.0);

/// Width and height (points) of the legend draw_legend draws.
core::Vec2 legend_size(cairo_t* cr, const std::vector<LegendEntry>& entries);
/// Draws the legend with its top-left corner at (x, y), on a white, framed box.
void draw_legend(cairo_t* cr, double x, double y, const std::vector<LegendEntry>& entries);

/// Draws the legend in the corner of `axes` that hides the fewest of `points` (page
/// coordinates of what is drawn there), inset a little.
void draw_legend_in_free_corner(cairo_t* cr, const Axes& axes,
                                const std::vector<LegendEntry>& entries,
                                const std::vector<std::vector<core::Vec2>>& points);

}  // namespace flockmap::plot
