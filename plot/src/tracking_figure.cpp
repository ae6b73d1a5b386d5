#include "flockmap/plot/tracking_figure.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "axes.hpp"
#include "canvas.hpp"
#include "legend.hpp"
#include "run_label.hpp"

namespace flockmap::plot {

namespace {

constexpr double kWidth = 600.0;
constexpr double kMargin = 12.0;
constexpr double kYAxisRoom = 50.0;
constexpr double kPlotHeight = 220.0;
constexpr double kBelowRoom = 36.0;
constexpr double kTurnDegrees = 20.0;  // a change of the target's heading counted as a turn
constexpr std::size_t kMaxTurnsDrawn = 40;

const LineStyle kErrorLine{viridis(0.28), 1.2, 1.0, {}};
const LineStyle kMeanLine{{0.84, 0.15, 0.16}, 1.1, 1.0, {5.0, 3.0}};
const LineStyle kTurnLine{{0.45, 0.45, 0.45}, 0.7, 1.0, {1.5, 2.0}};
const Rgb kHoldShade{0.92, 0.92, 0.92};

// Steps at which the leader's target changes heading by more than kTurnDegrees.
std::vector<core::Step> target_turns(const TrajectoryData& tr) {
  std::vector<core::Step> turns;
  const double cos_limit = std::cos(kTurnDegrees * kPi / 180.0);
  core::Vec2 heading(0.0, 0.0);
  for (std::size_t i = 1; i < tr.target.size(); ++i) {
    const core::Vec2 d = tr.target[i] - tr.target[i - 1];
    const double len = d.norm();
    if (!(len > 1e-12)) continue;
    const core::Vec2 u = d / len;
    if (heading.squaredNorm() > 0.0 && u.dot(heading) < cos_limit) {
      // a turn spread over a few steps (a rounded corner) counts once
      if (turns.empty() || tr.steps[i - 1] - turns.back() > 20) turns.push_back(tr.steps[i - 1]);
    }
    heading = u;
  }
  return turns;
}

// Steps the target stands still at the start (the leader's hold while the flock forms).
core::Step hold_end(const TrajectoryData& tr) {
  for (std::size_t i = 1; i < tr.target.size(); ++i) {
    if ((tr.target[i] - tr.target[0]).norm() > 1e-12) return tr.steps[i - 1];
  }
  return tr.steps.empty() ? 0 : tr.steps.front();
}

}  // namespace

Picture write_tracking_figure(const ResultsData& data, const std::filesystem::path& stem) {
  const SeriesData& s = data.series;
  const double x_lo = static_cast<double>(s.step.front());
  const double x_hi = std::max(static_cast<double>(s.step.back()), x_lo + 1.0);
  const Rect plot{kMargin + kYAxisRoom, kTitleRoom, kWidth - 2.0 * kMargin - kYAxisRoom,
                  kPlotHeight};
  const double height = std::ceil(plot.bottom() + kBelowRoom + 0.5 * kMargin);

  double y_hi = 0.0;
  for (double v : s.tracking_error) {
    if (std::isfinite(v)) y_hi = std::max(y_hi, v);
  }
  if (!(y_hi > 0.0)) y_hi = 1.0;
  const Axes axes(plot, x_lo, x_hi, 0.0, 1.08 * y_hi);

  // Mean after capture: from the first step the centre of mass comes within r of the target
  // (ALGORITHMS.md section 11).
  const double r = data.scenario.agents.comm_range;
  std::size_t capture = s.step.size();
  for (std::size_t i = 0; i < s.step.size(); ++i) {
    if (s.tracking_error[i] <= r) {
      capture = i;
      break;
    }
  }
  double sum = 0.0;
  std::size_t n = 0;
  for (std::size_t i = capture; i < s.step.size(); ++i) {
    if (std::isfinite(s.tracking_error[i])) {
      sum += s.tracking_error[i];
      ++n;
    }
  }
  const double mean = n > 0 ? sum / static_cast<double>(n) : std::nan("");

  std::vector<core::Vec2> line(s.step.size());
  for (std::size_t i = 0; i < s.step.size(); ++i) {
    line[i] = {axes.px(static_cast<double>(s.step[i])), axes.py(s.tracking_error[i])};
  }
  std::vector<core::Vec2> mean_line;
  if (n > 0) {
    mean_line = {{axes.px(static_cast<double>(s.step[capture])), axes.py(mean)},
                 {axes.px(x_hi), axes.py(mean)}};
  }
  const auto turns = target_turns(data.trajectories);
  const core::Step hold = hold_end(data.trajectories);

  std::vector<LegendEntry> legend = {line_entry("informed centre of mass to target", kErrorLine)};
  if (n > 0) {
    legend.push_back(line_entry(fmt::format("mean after capture, {:.3f}", mean), kMeanLine));
  }
  const bool draw_turns = !turns.empty() && turns.size() <= kMaxTurnsDrawn;
  if (draw_turns) legend.push_back(line_entry("target turns", kTurnLine));
  if (hold > s.step.front()) legend.push_back(patch_entry("target holds at start", kHoldShade));

  const std::string subtitle = run_label(data.scenario, static_cast<long long>(s.step.size()));

  return render_figure(stem, kWidth, height, [&](cairo_t* cr) {
    draw_title(cr, kWidth, "Tracking error of the informed agents' centre of mass", subtitle);
    cairo_save(cr);
    axes.clip(cr);
    if (hold > s.step.front()) {
      cairo_rectangle(cr, plot.x, plot.y, axes.px(static_cast<double>(hold)) - plot.x, plot.h);
      set_colour(cr, kHoldShade);
      cairo_fill(cr);
    }
    cairo_restore(cr);
    axes.draw_grid_lines(cr);
    cairo_save(cr);
    axes.clip(cr);
    if (draw_turns) {
      for (core::Step t : turns) {
        const double x = axes.px(static_cast<double>(t));
        stroke_polyline(cr, {{x, plot.y}, {x, plot.bottom()}}, kTurnLine);
      }
    }
    stroke_polyline(cr, line, kErrorLine);
    if (!mean_line.empty()) stroke_polyline(cr, mean_line, kMeanLine);
    cairo_restore(cr);
    axes.draw_frame(cr);
    axes.draw_x_axis(cr, "step");
    axes.draw_y_axis(cr, "tracking error");
    draw_legend_in_free_corner(cr, axes, legend, {line, mean_line});
  });
}

}  // namespace flockmap::plot
