#include "flockmap/plot/maps_figure.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "axes.hpp"
#include "canvas.hpp"
#include "heat_map.hpp"
#include "run_label.hpp"

namespace flockmap::plot {

namespace {

// Panel geometry, points.
constexpr double kMaxPlotWidth = 250.0;
constexpr double kMaxPlotHeight = 260.0;
constexpr double kYAxisRoom = 40.0;  // tick labels and "y" left of the plot
constexpr double kBarGap = 10.0;     // plot to colour bar
constexpr double kBarWidth = 11.0;
constexpr double kBarRoom = 54.0;         // colour bar ticks and label
constexpr double kPanelTitleRoom = 22.0;  // panel title above the plot
constexpr double kBelowRoom = 36.0;       // x axis under the plot
constexpr double kMargin = 12.0;
constexpr double kColumnGap = 14.0;
constexpr double kRowGap = 8.0;

struct Extent {
  double x_lo, x_hi, y_lo, y_hi;
};

Extent cell_extent(const core::Grid& g) {
  const double h = 0.5 * g.spacing();
  return {g.x_min() - h, g.x_max() + h, g.y_min() - h, g.y_max() + h};
}

struct Panel {
  const std::vector<double>* values;
  ColourScale scale;
  std::string title, bar_label;
};

void draw_panel(cairo_t* cr, const MapsLayout::Panel& p, const core::Grid& grid,
                const Panel& panel) {
  const Extent e = cell_extent(grid);
  Axes axes(p.plot, e.x_lo, e.x_hi, e.y_lo, e.y_hi);
  axes.use_equal_tick_steps();
  draw_heat_map(cr, axes, grid, *panel.values, panel.scale);
  axes.draw_frame(cr);
  axes.draw_x_axis(cr, "x");
  axes.draw_y_axis(cr, "y");
  draw_text(cr, panel.title, p.plot.x, p.frame.y + 5.0, 0.0, 0.0, TextStyle{kPanelTitleSize, true});
  const Rect bar{p.plot.right() + kBarGap, p.plot.y, kBarWidth, p.plot.h};
  draw_colour_bar(cr, bar, panel.scale, panel.bar_label);
  const bool any_unknown = std::any_of(panel.values->begin(), panel.values->end(),
                                       [](double v) { return std::isnan(v); });
  if (any_unknown) {
    const Rect swatch{bar.x, p.plot.bottom() + 9.0, kBarWidth, 9.0};
    draw_unknown_swatch(cr, swatch);
    draw_text(cr, "unknown", swatch.right() + 4.0, swatch.y + 0.5 * swatch.h, 0.0, 0.5,
              TextStyle{kLegendSize});
  }
}

}  // namespace

MapsLayout maps_layout(const core::Grid& grid) {
  const Extent e = cell_extent(grid);
  const double aspect = (e.y_hi - e.y_lo) / (e.x_hi - e.x_lo);
  double pw = kMaxPlotWidth;
  double ph = pw * aspect;
  if (ph > kMaxPlotHeight) {
    ph = kMaxPlotHeight;
    pw = ph / aspect;
  }
  const double frame_w = kYAxisRoom + pw + kBarGap + kBarWidth + kBarRoom;
  const double frame_h = kPanelTitleRoom + ph + kBelowRoom;
  MapsLayout l;
  l.width = std::ceil(2.0 * kMargin + 2.0 * frame_w + kColumnGap);
  l.height = std::ceil(kTitleRoom + 2.0 * frame_h + kRowGap + kMargin);
  auto panel = [&](int col, int row) {
    MapsLayout::Panel p;
    p.frame = {kMargin + col * (frame_w + kColumnGap), kTitleRoom + row * (frame_h + kRowGap),
               frame_w, frame_h};
    p.plot = {p.frame.x + kYAxisRoom, p.frame.y + kPanelTitleRoom, pw, ph};
    return p;
  };
  l.truth = panel(0, 0);
  l.estimate = panel(1, 0);
  l.error = panel(0, 1);
  l.confidence = panel(1, 1);
  return l;
}

core::Vec2 to_page(const Rect& plot, const core::Grid& grid, const core::Vec2& q) {
  const Extent e = cell_extent(grid);
  return Axes(plot, e.x_lo, e.x_hi, e.y_lo, e.y_hi).page(q);
}

Picture write_maps_figure(const ResultsData& data, const std::filesystem::path& stem) {
  const MapData& m = data.map;
  const MapsLayout layout = maps_layout(m.grid);

  std::vector<double> error(m.truth.size());
  double sum2 = 0.0, max_error = 0.0;
  std::size_t known = 0;
  for (std::size_t k = 0; k < error.size(); ++k) {
    error[k] = std::isfinite(m.estimate[k]) ? std::abs(m.estimate[k] - m.truth[k]) : std::nan("");
    if (std::isfinite(error[k])) {
      sum2 += error[k] * error[k];
      max_error = std::max(max_error, error[k]);
      ++known;
    }
  }
  const double coverage =
      error.empty() ? 0.0 : static_cast<double>(known) / static_cast<double>(error.size());
  const double rmse = known > 0 ? std::sqrt(sum2 / static_cast<double>(known)) : std::nan("");

  const ColourScale field_scale = finite_range({&m.truth, &m.estimate});
  ColourScale error_scale = finite_range({&error});
  error_scale.lo = 0.0;
  ColourScale confidence_scale = finite_range({&m.confidence});
  confidence_scale.lo = std::min(0.0, confidence_scale.lo);

  const Panel truth{&m.truth, field_scale, "Truth F(x, y)", "field value"};
  const Panel estimate{&m.estimate, field_scale,
                       fmt::format("Estimate (coverage {:.1f}%)", 100.0 * coverage), "field value"};
  const Panel abs_error{
      &error, error_scale,
      known > 0 ? fmt::format("|Estimate \u2212 truth| (RMSE {:.3g}, max {:.3g})", rmse, max_error)
                : std::string("|Estimate \u2212 truth|"),
      "absolute error"};
  const Panel confidence{&m.confidence, confidence_scale, "Confidence (fused weight)",
                         "confidence"};
  const std::string subtitle =
      run_label(data.scenario, static_cast<long long>(data.series.step.size()));

  return render_figure(stem, layout.width, layout.height, [&](cairo_t* cr) {
    draw_title(cr, layout.width, "Global map after the run", subtitle);
    draw_panel(cr, layout.truth, m.grid, truth);
    draw_panel(cr, layout.estimate, m.grid, estimate);
    draw_panel(cr, layout.error, m.grid, abs_error);
    draw_panel(cr, layout.confidence, m.grid, confidence);
  });
}

}  // namespace flockmap::plot
