#include "axes.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "canvas.hpp"

namespace flockmap::plot {

namespace {
constexpr double kTickLength = 3.5;
constexpr double kTickGap = 2.5;  // between a tick and its label
const Rgb kAxisColour{0.15, 0.15, 0.15};
}  // namespace

double nice_step(double lo, double hi, int approx) {
  if (!(hi > lo) || !std::isfinite(lo) || !std::isfinite(hi)) return 1.0;
  const double raw = (hi - lo) / std::max(approx, 1);
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  double step = magnitude;
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0}) {
    step = m * magnitude;
    if (step >= raw * (1.0 - 1e-9)) break;
  }
  return step;
}

std::vector<double> ticks_every(double lo, double hi, double step) {
  std::vector<double> ticks;
  if (!(hi > lo) || !(step > 0.0) || !std::isfinite(lo) || !std::isfinite(hi)) return ticks;
  const double first = std::ceil(lo / step - 1e-9) * step;
  for (int i = 0; i < 1000; ++i) {
    const double v = first + i * step;
    if (v > hi + 1e-9 * step) break;
    ticks.push_back(std::abs(v) < 1e-12 * step ? 0.0 : v);
  }
  return ticks;
}

std::vector<double> nice_ticks(double lo, double hi, int approx) {
  return ticks_every(lo, hi, nice_step(lo, hi, approx));
}

std::string format_tick(double v, double step) {
  int decimals = 0;
  if (step > 0.0 && std::isfinite(step)) {
    // enough decimals that v's nonzero digits at the step's scale show (2.5 needs one)
    for (decimals = std::max(0, -static_cast<int>(std::floor(std::log10(step) + 1e-9)));
         decimals < 6; ++decimals) {
      const double scaled = step * std::pow(10.0, decimals);
      if (std::abs(scaled - std::round(scaled)) < 1e-6) break;
    }
  }
  std::string s = fmt::format("{:.{}f}", std::abs(v), decimals);
  const bool zero = s.find_first_not_of("0.") == std::string::npos;
  if (v < 0.0 && !zero) s = "\u2212" + s;
  return s;
}

Axes::Axes(const Rect& area, double x_lo, double x_hi, double y_lo, double y_hi)
    : area_(area), x_lo_(x_lo), x_hi_(x_hi), y_lo_(y_lo), y_hi_(y_hi) {
  x_ticks_ = nice_ticks(x_lo, x_hi, std::max(2, static_cast<int>(area.w / 55.0)));
  y_ticks_ = nice_ticks(y_lo, y_hi, std::max(2, static_cast<int>(area.h / 32.0)));
}

void Axes::use_equal_tick_steps() {
  const double step =
      std::min(nice_step(x_lo_, x_hi_, std::max(2, static_cast<int>(area_.w / 55.0))),
               nice_step(y_lo_, y_hi_, std::max(2, static_cast<int>(area_.h / 32.0))));
  x_ticks_ = ticks_every(x_lo_, x_hi_, step);
  y_ticks_ = ticks_every(y_lo_, y_hi_, step);
}

void Axes::clip(cairo_t* cr) const {
  cairo_rectangle(cr, area_.x, area_.y, area_.w, area_.h);
  cairo_clip(cr);
}

void Axes::draw_grid_lines(cairo_t* cr) const {
  cairo_save(cr);
  cairo_set_source_rgb(cr, 0.9, 0.9, 0.9);
  cairo_set_line_width(cr, 0.5);
  for (double t : x_ticks_) {
    cairo_move_to(cr, px(t), area_.y);
    cairo_line_to(cr, px(t), area_.bottom());
  }
  for (double t : y_ticks_) {
    cairo_move_to(cr, area_.x, py(t));
    cairo_line_to(cr, area_.right(), py(t));
  }
  cairo_stroke(cr);
  cairo_restore(cr);
}

void Axes::draw_frame(cairo_t* cr) const {
  cairo_save(cr);
  set_colour(cr, kAxisColour);
  cairo_set_line_width(cr, 0.8);
  cairo_set_dash(cr, nullptr, 0, 0.0);
  cairo_rectangle(cr, area_.x, area_.y, area_.w, area_.h);
  cairo_stroke(cr);
  cairo_restore(cr);
}

void Axes::draw_x_axis(cairo_t* cr, const std::string& label, bool tick_labels) const {
  cairo_save(cr);
  set_colour(cr, kAxisColour);
  cairo_set_line_width(cr, 0.8);
  cairo_set_dash(cr, nullptr, 0, 0.0);
  for (double t : x_ticks_) {
    cairo_move_to(cr, px(t), area_.bottom());
    cairo_line_to(cr, px(t), area_.bottom() + kTickLength);
  }
  cairo_stroke(cr);
  cairo_restore(cr);
  const double step = x_ticks_.size() >= 2 ? x_ticks_[1] - x_ticks_[0] : 1.0;
  const double label_top = area_.bottom() + kTickLength + kTickGap;
  if (tick_labels) {
    for (double t : x_ticks_) {
      draw_text(cr, format_tick(t, step), px(t), label_top, 0.5, 0.0, TextStyle{kTickSize});
    }
  }
  draw_text(cr, label, area_.x + 0.5 * area_.w, label_top + kTickSize + 5.0, 0.5, 0.0,
            TextStyle{kLabelSize});
}

void Axes::draw_y_axis(cairo_t* cr, const std::string& label) const {
  cairo_save(cr);
  set_colour(cr, kAxisColour);
  cairo_set_line_width(cr, 0.8);
  cairo_set_dash(cr, nullptr, 0, 0.0);
  for (double t : y_ticks_) {
    cairo_move_to(cr, area_.x, py(t));
    cairo_line_to(cr, area_.x - kTickLength, py(t));
  }
  cairo_stroke(cr);
  cairo_restore(cr);
  const double step = y_ticks_.size() >= 2 ? y_ticks_[1] - y_ticks_[0] : 1.0;
  const double right = area_.x - kTickLength - kTickGap;
  double widest = 0.0;
  for (double t : y_ticks_) {
    const std::string s = format_tick(t, step);
    widest = std::max(widest, text_width(cr, s, TextStyle{kTickSize}));
    draw_text(cr, s, right, py(t), 1.0, 0.5, TextStyle{kTickSize});
  }
  draw_text(cr, label, right - widest - 6.0, area_.y + 0.5 * area_.h, 0.5, 1.0,
            TextStyle{kLabelSize}, 0.5 * kPi);
}

}  // namespace flockmap::plot
