#include "flockmap/plot/trajectories_figure.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "axes.hpp"
#include "canvas.hpp"
#include "flockmap/plot/simplify.hpp"
#include "heat_map.hpp"
#include "legend.hpp"
#include "run_label.hpp"

namespace flockmap::plot {

namespace {

constexpr double kMaxPlotSide = 430.0;
constexpr double kMargin = 12.0;
constexpr double kYAxisRoom = 44.0;
constexpr double kBelowRoom = 36.0;
constexpr double kBarGap = 10.0;
constexpr double kBarWidth = 11.0;
constexpr double kLegendGap = 14.0;
constexpr int kSnapshots = 4;
constexpr double kFieldFade = 0.45;  // background map mixed this far towards white

const LineStyle kAgentLine{{0.18, 0.18, 0.18}, 0.7, 0.9, {}};
const LineStyle kInformedLine{{0.84, 0.15, 0.16}, 1.6, 1.0, {}};
const LineStyle kTargetLine{{0.10, 0.35, 0.85}, 1.2, 1.0, {5.0, 3.0}};
const LineStyle kSensingLine{{0.05, 0.05, 0.05}, 0.5, 0.3, {}};

struct Box {
  double x_lo = std::numeric_limits<double>::infinity(), x_hi = -x_lo, y_lo = x_lo, y_hi = -x_lo;
  void add(double x, double y, double r = 0.0) {
    if (!std::isfinite(x) || !std::isfinite(y)) return;
    x_lo = std::min(x_lo, x - r);
    x_hi = std::max(x_hi, x + r);
    y_lo = std::min(y_lo, y - r);
    y_hi = std::max(y_hi, y + r);
  }
};

// Evenly spaced interior steps (start and end are marked anyway), as indices into steps.
std::vector<std::size_t> snapshot_indices(std::size_t steps) {
  std::vector<std::size_t> out;
  if (steps == 0) return out;
  for (int i = 1; i <= kSnapshots; ++i) {
    const auto k = static_cast<std::size_t>(
        std::llround(static_cast<double>(i) * static_cast<double>(steps - 1) / (kSnapshots + 1)));
    if (out.empty() || k != out.back()) out.push_back(k);
  }
  return out;
}

// Index of `step` in the track, or -1 if the agent has no row there.
long find_step(const Track& t, core::Step step) {
  const auto it = std::lower_bound(t.steps.begin(), t.steps.end(), step);
  return it != t.steps.end() && *it == step ? static_cast<long>(it - t.steps.begin()) : -1;
}

// Arrowheads along the path (page coordinates) at the middle of each long straight stretch,
// pointing the way the path runs.
void draw_direction_arrows(cairo_t* cr, const std::vector<core::Vec2>& page, const Rgb& colour) {
  constexpr double kMinStretch = 60.0;  // points
  constexpr double kSize = 6.0;
  std::vector<core::Vec2> finite;
  for (const auto& p : page) {
    if (p.allFinite()) finite.push_back(p);
  }
  const auto keep = simplify_polyline(finite, 1.0);
  for (std::size_t i = 1; i < keep.size(); ++i) {
    const core::Vec2 a = finite[keep[i - 1]], b = finite[keep[i]];
    const double len = (b - a).norm();
    if (len < kMinStretch) continue;
    const core::Vec2 u = (b - a) / len, n(-u.y(), u.x());
    const core::Vec2 tip = 0.5 * (a + b) + 0.5 * kSize * u;
    const core::Vec2 l = tip - kSize * u + 0.45 * kSize * n, r = tip - kSize * u - 0.45 * kSize * n;
    cairo_save(cr);
    cairo_move_to(cr, tip.x(), tip.y());
    cairo_line_to(cr, l.x(), l.y());
    cairo_line_to(cr, r.x(), r.y());
    cairo_close_path(cr);
    set_colour(cr, colour);
    cairo_fill(cr);
    cairo_restore(cr);
  }
}

double sensing_range(const scenario::Scenario& s, std::size_t agent) {
  const auto& r = s.agents.sensing_range;
  if (agent < r.size()) return r[agent];
  return r.empty() ? 0.0 : r.back();
}

}  // namespace

Picture write_trajectories_figure(const ResultsData& data, const std::filesystem::path& stem) {
  const auto& tr = data.trajectories;
  const auto& grid = data.map.grid;
  const auto snapshots = snapshot_indices(tr.steps.size());

  // The extent: the grid's cells, every position, the target, and the sensing circles drawn.
  Box box;
  const double h = 0.5 * grid.spacing();
  box.add(grid.x_min() - h, grid.y_min() - h);
  box.add(grid.x_max() + h, grid.y_max() + h);
  for (const auto& q : tr.target) box.add(q.x(), q.y());
  for (const auto& t : tr.agents) {
    for (const auto& q : t.q) box.add(q.x(), q.y());
    for (std::size_t s : snapshots) {
      const long i = find_step(t, tr.steps[s]);
      if (i >= 0) {
        const auto& q = t.q[static_cast<std::size_t>(i)];
        box.add(q.x(), q.y(), sensing_range(data.scenario, static_cast<std::size_t>(t.agent)));
      }
    }
  }
  const double pad = 0.04 * std::max(box.x_hi - box.x_lo, box.y_hi - box.y_lo);
  box.x_lo -= pad;
  box.x_hi += pad;
  box.y_lo -= pad;
  box.y_hi += pad;
  const double scale = kMaxPlotSide / std::max(box.x_hi - box.x_lo, box.y_hi - box.y_lo);
  const Rect plot{kMargin + kYAxisRoom, kTitleRoom, scale * (box.x_hi - box.x_lo),
                  scale * (box.y_hi - box.y_lo)};

  ColourScale field = finite_range({&data.map.truth});
  field.fade = kFieldFade;
  const Rect bar{plot.right() + kBarGap, plot.y, kBarWidth, std::min(plot.h, 240.0)};

  std::string snapshot_steps;
  for (std::size_t s : snapshots) {
    snapshot_steps += (snapshot_steps.empty() ? "" : ", ") + std::to_string(tr.steps[s]);
  }
  std::vector<LegendEntry> legend = {
      line_entry("agent path", kAgentLine),
      line_entry("informed (follows the target)", kInformedLine),
      line_entry("leader's target path", kTargetLine),
      marker_entry("start", Marker::circle, kAgentLine.colour, false),
      marker_entry("end", Marker::square, kAgentLine.colour, true),
      {"sensing range at steps",
       [](cairo_t* cr, const Rect& r) {
         cairo_save(cr);
         apply_line_style(cr, kSensingLine);
         cairo_arc(cr, r.x + 0.5 * r.w, r.y + 0.5 * r.h, 0.5 * r.h + 1.0, 0.0, 2.0 * kPi);
         cairo_stroke(cr);
         cairo_restore(cr);
         draw_marker(cr, Marker::dot, r.x + 0.5 * r.w, r.y + 0.5 * r.h, 2.5, {0.1, 0.1, 0.1}, true);
       }},
      {"  " + snapshot_steps, [](cairo_t*, const Rect&) {}},
  };

  ScratchContext scratch;
  const double bar_room = colour_bar_label_room(scratch.get(), field, bar.h);
  const double legend_x = bar.right() + bar_room + kLegendGap;
  const core::Vec2 legend_wh = legend_size(scratch.get(), legend);
  const std::string title = "Agent trajectories over the true field";
  const std::string subtitle = run_label(data.scenario, static_cast<long long>(tr.steps.size()));
  const double width =
      std::ceil(std::max(legend_x + legend_wh.x() + kMargin,
                         text_width(scratch.get(), subtitle, TextStyle{kLabelSize}) + 2 * kMargin));
  const double height = std::ceil(plot.bottom() + kBelowRoom + kMargin * 0.5);

  Axes axes(plot, box.x_lo, box.x_hi, box.y_lo, box.y_hi);
  axes.use_equal_tick_steps();

  return render_figure(stem, width, height, [&](cairo_t* cr) {
    draw_title(cr, width, title, subtitle);
    draw_heat_map(cr, axes, grid, data.map.truth, field);
    cairo_save(cr);
    axes.clip(cr);

    // the mapped region's border
    cairo_rectangle(cr, axes.px(grid.x_min() - h), axes.py(grid.y_max() + h),
                    axes.px(grid.x_max() + h) - axes.px(grid.x_min() - h),
                    axes.py(grid.y_min() - h) - axes.py(grid.y_max() + h));
    cairo_set_source_rgba(cr, 0.3, 0.3, 0.3, 0.8);
    cairo_set_line_width(cr, 0.5);
    cairo_stroke(cr);

    // sensing circles at the snapshots; each labelled with its step beside the circles (drawn
    // last, over the paths), where it overlaps no other label
    struct Label {
      std::string text;
      Rect box;
    };
    std::vector<Label> labels;
    const TextStyle label_style{kLegendSize, false, {0.05, 0.05, 0.05}, true};
    for (std::size_t s : snapshots) {
      Box circles;
      for (const auto& t : tr.agents) {
        const long i = find_step(t, tr.steps[s]);
        if (i < 0) continue;
        const core::Vec2 q = t.q[static_cast<std::size_t>(i)];
        if (!std::isfinite(q.x()) || !std::isfinite(q.y())) continue;
        const double r = sensing_range(data.scenario, static_cast<std::size_t>(t.agent));
        cairo_save(cr);
        apply_line_style(cr, kSensingLine);
        cairo_new_path(cr);
        cairo_arc(cr, axes.px(q.x()), axes.py(q.y()), r * axes.x_scale(), 0.0, 2.0 * kPi);
        cairo_stroke(cr);
        cairo_restore(cr);
        circles.add(q.x(), q.y(), r);
      }
      if (!std::isfinite(circles.x_lo)) continue;
      const std::string text = fmt::format("step {}", tr.steps[s]);
      const double w = text_width(cr, text, label_style), lh = kLegendSize;
      const double left = axes.px(circles.x_lo), right = axes.px(circles.x_hi);
      const double top = axes.py(circles.y_hi), bottom = axes.py(circles.y_lo);
      const double cx = 0.5 * (left + right), cy = 0.5 * (top + bottom);
      const Rect candidates[] = {{cx - 0.5 * w, top - 3.0 - lh, w, lh},
                                 {cx - 0.5 * w, bottom + 3.0, w, lh},
                                 {right + 3.0, cy - 0.5 * lh, w, lh},
                                 {left - 3.0 - w, cy - 0.5 * lh, w, lh}};
      auto fits = [&](const Rect& c) {
        if (c.x < plot.x + 2.0 || c.right() > plot.right() - 2.0 || c.y < plot.y + 2.0 ||
            c.bottom() > plot.bottom() - 2.0) {
          return false;
        }
        for (const auto& l : labels) {
          if (c.x < l.box.right() + 2.0 && l.box.x < c.right() + 2.0 &&
              c.y < l.box.bottom() + 2.0 && l.box.y < c.bottom() + 2.0) {
            return false;
          }
        }
        return true;
      };
      Rect chosen = candidates[0];
      for (const Rect& c : candidates) {
        if (fits(c)) {
          chosen = c;
          break;
        }
      }
      labels.push_back({text, chosen});
    }

    // the leader's target path
    std::vector<core::Vec2> page;
    page.reserve(tr.target.size());
    for (const auto& q : tr.target) page.push_back(axes.page(q));
    stroke_polyline(cr, page, kTargetLine);
    draw_direction_arrows(cr, page, kTargetLine.colour);

    // each agent: whole path thin, informed stretches thick over it
    for (const auto& t : tr.agents) {
      page.clear();
      for (const auto& q : t.q) page.push_back(axes.page(q));
      stroke_polyline(cr, page, kAgentLine);
    }
    for (const auto& t : tr.agents) {
      if (!t.ever_informed()) continue;
      page.clear();
      for (std::size_t i = 0; i < t.q.size(); ++i) {
        // a stretch runs while informed; NaN breaks it where the agent is not
        const bool on = t.informed[i] || (i > 0 && t.informed[i - 1]);
        page.push_back(on ? axes.page(t.q[i]) : core::Vec2(std::nan(""), std::nan("")));
      }
      stroke_polyline(cr, page, kInformedLine);
    }

    // positions at the snapshots, start and end markers
    for (const auto& t : tr.agents) {
      const bool informed = t.ever_informed();
      const Rgb colour = informed ? kInformedLine.colour : kAgentLine.colour;
      for (std::size_t s : snapshots) {
        const long i = find_step(t, tr.steps[s]);
        if (i < 0) continue;
        const core::Vec2 p = axes.page(t.q[static_cast<std::size_t>(i)]);
        draw_marker(cr, Marker::dot, p.x(), p.y(), 2.8, colour, true);
      }
      // first and last finite positions
      auto first =
          std::find_if(t.q.begin(), t.q.end(), [](const core::Vec2& q) { return q.allFinite(); });
      auto last =
          std::find_if(t.q.rbegin(), t.q.rend(), [](const core::Vec2& q) { return q.allFinite(); });
      if (first == t.q.end()) continue;
      const core::Vec2 a = axes.page(*first), b = axes.page(*last);
      draw_marker(cr, Marker::circle, a.x(), a.y(), 5.0, colour, false, 0.9);
      draw_marker(cr, Marker::square, b.x(), b.y(), 4.6, colour, true, 0.6);
    }
    for (const auto& l : labels) {
      draw_text(cr, l.text, l.box.x, l.box.y + 0.5 * l.box.h, 0.0, 0.5, label_style);
    }
    cairo_restore(cr);

    axes.draw_frame(cr);
    axes.draw_x_axis(cr, "x");
    axes.draw_y_axis(cr, "y");
    draw_colour_bar(cr, bar, field, "true field F");
    draw_legend(cr, legend_x, plot.y, legend);
  });
}

}  // namespace flockmap::plot
