#include "heat_map.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "canvas.hpp"

namespace flockmap::plot {

namespace {

const Rgb kUnknownFill{0.88, 0.88, 0.88};
const Rgb kUnknownHatch{0.62, 0.62, 0.62};
constexpr double kHatchSpacing = 3.0;  // points between hatch lines

// Diagonal hatch lines over `r` (the caller clips).
void hatch(cairo_t* cr, const Rect& r) {
  cairo_save(cr);
  set_colour(cr, kUnknownHatch);
  cairo_set_line_width(cr, 0.6);
  for (double d = -r.h; d < r.w; d += kHatchSpacing) {
    cairo_move_to(cr, r.x + d, r.bottom());
    cairo_line_to(cr, r.x + d + r.h, r.y);
  }
  cairo_stroke(cr);
  cairo_restore(cr);
}

std::vector<double> colour_bar_ticks(const ColourScale& s, double bar_height) {
  return nice_ticks(s.lo, s.hi, std::max(2, static_cast<int>(bar_height / 32.0)));
}

}  // namespace

Rgb ColourScale::at(double v) const {
  const Rgb c = viridis((v - lo) / (hi - lo));
  return fade > 0.0 ? mix(c, Rgb{1.0, 1.0, 1.0}, fade) : c;
}

ColourScale finite_range(const std::vector<const std::vector<double>*>& values) {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -lo;
  for (const auto* v : values) {
    for (double x : *v) {
      if (std::isfinite(x)) {
        lo = std::min(lo, x);
        hi = std::max(hi, x);
      }
    }
  }
  ColourScale s;
  if (!(lo <= hi)) return s;
  if (hi - lo <= 1e-12 * std::max(1.0, std::abs(hi))) {
    const double pad = std::max(0.5, 0.05 * std::abs(hi));
    lo -= pad;
    hi += pad;
  }
  s.lo = lo;
  s.hi = hi;
  return s;
}

void draw_heat_map(cairo_t* cr, const Axes& axes, const core::Grid& grid,
                   const std::vector<double>& values, const ColourScale& scale) {
  cairo_save(cr);
  axes.clip(cr);
  const double h = 0.5 * grid.spacing();
  // Each cell reaches a little into its right and upper neighbours, which are drawn after
  // it, so no hairline seams show between cells of a vector picture.
  const double overlap = 0.4;
  bool any_unknown = false;
  for (core::CellId k = 0; k < grid.size(); ++k) {
    const double v = values[static_cast<std::size_t>(k)];
    if (!std::isfinite(v)) {
      any_unknown = true;
      continue;
    }
    const core::Vec2 c = grid.centre(k);
    const double x0 = axes.px(c.x() - h), x1 = axes.px(c.x() + h);
    const double y0 = axes.py(c.y() + h), y1 = axes.py(c.y() - h);
    set_colour(cr, scale.at(v));
    cairo_rectangle(cr, x0, y0 - overlap, x1 - x0 + overlap, y1 - y0 + overlap);
    cairo_fill(cr);
  }
  if (any_unknown) {
    cairo_new_path(cr);
    for (core::CellId k = 0; k < grid.size(); ++k) {
      if (std::isfinite(values[static_cast<std::size_t>(k)])) continue;
      const core::Vec2 c = grid.centre(k);
      const double x0 = axes.px(c.x() - h), x1 = axes.px(c.x() + h);
      const double y0 = axes.py(c.y() + h), y1 = axes.py(c.y() - h);
      cairo_rectangle(cr, x0, y0, x1 - x0, y1 - y0);
    }
    set_colour(cr, kUnknownFill);
    cairo_fill_preserve(cr);
    cairo_clip(cr);
    hatch(cr, axes.area());
  }
  cairo_restore(cr);
}

void draw_unknown_swatch(cairo_t* cr, const Rect& r) {
  cairo_save(cr);
  cairo_rectangle(cr, r.x, r.y, r.w, r.h);
  set_colour(cr, kUnknownFill);
  cairo_fill_preserve(cr);
  cairo_clip(cr);
  hatch(cr, r);
  cairo_restore(cr);
  cairo_save(cr);
  cairo_rectangle(cr, r.x, r.y, r.w, r.h);
  set_colour(cr, Rgb{0.15, 0.15, 0.15});
  cairo_set_line_width(cr, 0.6);
  cairo_stroke(cr);
  cairo_restore(cr);
}

double colour_bar_label_room(cairo_t* cr, const ColourScale& scale, double bar_height) {
  const auto ticks = colour_bar_ticks(scale, bar_height);
  const double step = ticks.size() >= 2 ? ticks[1] - ticks[0] : 1.0;
  double widest = 0.0;
  for (double t : ticks) {
    widest = std::max(widest, text_width(cr, format_tick(t, step), TextStyle{kTickSize}));
  }
  return 3.5 + 2.5 + widest + 6.0 + kLabelSize;
}

double draw_colour_bar(cairo_t* cr, const Rect& bar, const ColourScale& scale,
                       const std::string& label) {
  cairo_save(cr);
  cairo_pattern_t* gradient = cairo_pattern_create_linear(0.0, bar.bottom(), 0.0, bar.y);
  constexpr int kStops = 64;
  for (int i = 0; i <= kStops; ++i) {
    const double f = static_cast<double>(i) / kStops;
    const Rgb c = scale.at(scale.lo + f * (scale.hi - scale.lo));
    cairo_pattern_add_color_stop_rgb(gradient, f, c.r, c.g, c.b);
  }
  cairo_rectangle(cr, bar.x, bar.y, bar.w, bar.h);
  cairo_set_source(cr, gradient);
  cairo_fill(cr);
  cairo_pattern_destroy(gradient);
  cairo_rectangle(cr, bar.x, bar.y, bar.w, bar.h);
  cairo_set_source_rgb(cr, 0.15, 0.15, 0.15);
  cairo_set_line_width(cr, 0.6);
  cairo_stroke(cr);
  cairo_restore(cr);

  const Axes axis(bar, 0.0, 1.0, scale.lo, scale.hi);
  const auto ticks = colour_bar_ticks(scale, bar.h);
  const double step = ticks.size() >= 2 ? ticks[1] - ticks[0] : 1.0;
  cairo_save(cr);
  cairo_set_source_rgb(cr, 0.15, 0.15, 0.15);
  cairo_set_line_width(cr, 0.6);
  for (double t : ticks) {
    cairo_move_to(cr, bar.right(), axis.py(t));
    cairo_line_to(cr, bar.right() + 3.5, axis.py(t));
  }
  cairo_stroke(cr);
  cairo_restore(cr);
  double widest = 0.0;
  for (double t : ticks) {
    const std::string s = format_tick(t, step);
    widest = std::max(widest, text_width(cr, s, TextStyle{kTickSize}));
    draw_text(cr, s, bar.right() + 6.0, axis.py(t), 0.0, 0.5, TextStyle{kTickSize});
  }
  const double label_x = bar.right() + 6.0 + widest + 6.0;
  // upright, reading bottom to top, its letters' tops towards the bar
  draw_text(cr, label, label_x, bar.y + 0.5 * bar.h, 0.5, 0.0, TextStyle{kLabelSize}, 0.5 * kPi);
  return label_x + kLabelSize;
}

}  // namespace flockmap::plot
