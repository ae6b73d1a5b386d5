#include "legend.hpp"

#include <array>
#include <limits>

namespace flockmap::plot {

namespace {
constexpr double kSwatchWidth = 22.0;
constexpr double kSwatchHeight = 8.0;
constexpr double kRowHeight = 12.5;
constexpr double kPadding = 5.0;
constexpr double kInset = 6.0;
}  // namespace

LegendEntry line_entry(const std::string& label, const LineStyle& style) {
  return {label, [style](cairo_t* cr, const Rect& r) {
            const double y = r.y + 0.5 * r.h;
            stroke_polyline(cr, {{r.x, y}, {r.right(), y}}, style);
          }};
}

LegendEntry marker_entry(const std::string& label, Marker m, const Rgb& colour, bool filled) {
  return {label, [=](cairo_t* cr, const Rect& r) {
            draw_marker(cr, m, r.x + 0.5 * r.w, r.y + 0.5 * r.h, 6.0, colour, filled);
          }};
}

LegendEntry patch_entry(const std::string& label, const Rgb& colour, double alpha) {
  return {label, [=](cairo_t* cr, const Rect& r) {
            cairo_save(cr);
            cairo_rectangle(cr, r.x, r.y, r.w, r.h);
            set_colour(cr, colour, alpha);
            cairo_fill(cr);
            cairo_restore(cr);
          }};
}

core::Vec2 legend_size(cairo_t* cr, const std::vector<LegendEntry>& entries) {
  double widest = 0.0;
  for (const auto& e : entries) {
    widest = std::max(widest, text_width(cr, e.label, TextStyle{kLegendSize}));
  }
  return {2.0 * kPadding + kSwatchWidth + 5.0 + widest,
          2.0 * kPadding + kRowHeight * static_cast<double>(entries.size()) - 3.0};
}

void draw_legend(cairo_t* cr, double x, double y, const std::vector<LegendEntry>& entries) {
  const core::Vec2 size = legend_size(cr, entries);
  cairo_save(cr);
  cairo_rectangle(cr, x, y, size.x(), size.y());
  cairo_set_source_rgba(cr, 1.0, 1.0, 1.0, 0.92);
  cairo_fill_preserve(cr);
  cairo_set_source_rgb(cr, 0.7, 0.7, 0.7);
  cairo_set_line_width(cr, 0.6);
  cairo_stroke(cr);
  cairo_restore(cr);
  double row_y = y + kPadding;
  for (const auto& e : entries) {
    const Rect swatch{x + kPadding, row_y + 0.5 * (kRowHeight - 3.0 - kSwatchHeight), kSwatchWidth,
                      kSwatchHeight};
    e.draw_swatch(cr, swatch);
    draw_text(cr, e.label, swatch.right() + 5.0, swatch.y + 0.5 * kSwatchHeight, 0.0, 0.5,
              TextStyle{kLegendSize});
    row_y += kRowHeight;
  }
}

void draw_legend_in_free_corner(cairo_t* cr, const Axes& axes,
                                const std::vector<LegendEntry>& entries,
                                const std::vector<std::vector<core::Vec2>>& points) {
  const core::Vec2 size = legend_size(cr, entries);
  const Rect& a = axes.area();
  const std::array<core::Vec2, 4> corners = {
      core::Vec2{a.right() - kInset - size.x(), a.y + kInset},                    // upper right
      core::Vec2{a.x + kInset, a.y + kInset},                                     // upper left
      core::Vec2{a.right() - kInset - size.x(), a.bottom() - kInset - size.y()},  // lower right
      core::Vec2{a.x + kInset, a.bottom() - kInset - size.y()}};                  // lower left
  std::size_t best = 0;
  std::size_t best_hidden = std::numeric_limits<std::size_t>::max();
  for (std::size_t c = 0; c < corners.size(); ++c) {
    const Rect box{corners[c].x() - 2.0, corners[c].y() - 2.0, size.x() + 4.0, size.y() + 4.0};
    std::size_t hidden = 0;
    for (const auto& line : points) {
      for (const auto& p : line) hidden += box.contains(p.x(), p.y()) ? 1 : 0;
    }
    if (hidden < best_hidden) {
      best_hidden = hidden;
      best = c;
    }
  }
  draw_legend(cr, corners[best].x(), corners[best].y(), entries);
}

}  // namespace flockmap::plot
