#pragma once
// A rectangular plotting area with linear x and y scales, its ticks and labels (private).

#include <string>
#include <vector>

#include <cairo.h>

#include "flockmap/core/types.hpp"
#include "flockmap/plot/figure.hpp"

namespace flockmap::plot {

/// A round step (1, 2, 2.5 or 5 times a power of ten) giving about `approx` steps over [lo, hi].
double nice_step(double lo, double hi, int approx);
/// The multiples of `step` in [lo, hi].
std::vector<double> ticks_every(double lo, double hi, double step);
/// About `approx` round values in [lo, hi]: ticks_every(lo, hi, nice_step(lo, hi, approx)).
std::vector<double> nice_ticks(double lo, double hi, int approx);
/// v with as many decimals as the tick step needs, a true minus sign, never "-0".
std::string format_tick(double v, double step);

class Axes {
 public:
  /// Maps [x_lo, x_hi] x [y_lo, y_hi] onto `area` (y upwards).
  Axes(const Rect& area, double x_lo, double x_hi, double y_lo, double y_hi);

  double px(double x) const { return area_.x + (x - x_lo_) / (x_hi_ - x_lo_) * area_.w; }
  double py(double y) const { return area_.bottom() - (y - y_lo_) / (y_hi_ - y_lo_) * area_.h; }
  core::Vec2 page(const core::Vec2& q) const { return {px(q.x()), py(q.y())}; }
  /// Points per field unit along x.
  double x_scale() const { return area_.w / (x_hi_ - x_lo_); }
  const Rect& area() const { return area_; }
  double x_lo() const { return x_lo_; }
  double x_hi() const { return x_hi_; }
  double y_lo() const { return y_lo_; }
  double y_hi() const { return y_hi_; }

  void set_x_ticks(std::vector<double> ticks) { x_ticks_ = std::move(ticks); }
  void set_y_ticks(std::vector<double> ticks) { y_ticks_ = std::move(ticks); }
  const std::vector<double>& x_ticks() const { return x_ticks_; }
  const std::vector<double>& y_ticks() const { return y_ticks_; }
  /// Ticks at the same step on both axes (the finer of the two), for maps drawn to scale.
  void use_equal_tick_steps();

  /// Intersects the clip region with the area (wrap in cairo_save / cairo_restore).
  void clip(cairo_t* cr) const;
  void draw_grid_lines(cairo_t* cr) const;
  void draw_frame(cairo_t* cr) const;
  /// Ticks below the area, their labels (unless !tick_labels) and `label` under them.
  void draw_x_axis(cairo_t* cr, const std::string& label, bool tick_labels = true) const;
  /// Ticks left of the area, their labels, and `label` turned upright left of them.
  void draw_y_axis(cairo_t* cr, const std::string& label) const;

  /// The room below the area that draw_x_axis uses, and left of it for draw_y_axis.
  static constexpr double kXAxisDepth = 30.0;

 private:
  Rect area_;
  double x_lo_, x_hi_, y_lo_, y_hi_;
  std::vector<double> x_ticks_, y_ticks_;
};

}  // namespace flockmap::plot
