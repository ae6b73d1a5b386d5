#include "flockmap/plot/error_figure.hpp"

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
constexpr double kTopHeight = 170.0;
constexpr double kPanelGap = 12.0;
constexpr double kBottomHeight = 110.0;
constexpr double kBelowRoom = 36.0;

const LineStyle kRmseLine{viridis(0.3), 2.0, 0.85, {}};
const LineStyle kCentralLine{{0.05, 0.05, 0.05}, 0.8, 1.0, {3.0, 2.0}};
const LineStyle kCoverageLine{viridis(0.62), 1.4, 1.0, {}};

double finite_max(const std::vector<double>& v) {
  double m = 0.0;
  for (double x : v) {
    if (std::isfinite(x)) m = std::max(m, x);
  }
  return m;
}

double last_finite(const std::vector<double>& v) {
  for (auto it = v.rbegin(); it != v.rend(); ++it) {
    if (std::isfinite(*it)) return *it;
  }
  return std::nan("");
}

std::vector<core::Vec2> to_page(const Axes& a, const std::vector<core::Step>& x,
                                const std::vector<double>& y, double y_factor = 1.0) {
  std::vector<core::Vec2> out(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    out[i] = {a.px(static_cast<double>(x[i])), a.py(y_factor * y[i])};
  }
  return out;
}

}  // namespace

Picture write_error_figure(const ResultsData& data, const std::filesystem::path& stem) {
  const SeriesData& s = data.series;
  const double x_lo = static_cast<double>(s.step.front());
  const double x_hi = std::max(static_cast<double>(s.step.back()), x_lo + 1.0);
  const double plot_w = kWidth - kMargin - kYAxisRoom - kMargin;
  const Rect top{kMargin + kYAxisRoom, kTitleRoom, plot_w, kTopHeight};
  const Rect bottom{top.x, top.bottom() + kPanelGap, plot_w, kBottomHeight};
  const double height = std::ceil(bottom.bottom() + kBelowRoom + 0.5 * kMargin);

  double y_hi = std::max(finite_max(s.rmse), finite_max(s.centralized_rmse));
  if (!(y_hi > 0.0)) y_hi = 1.0;
  Axes rmse_axes(top, x_lo, x_hi, 0.0, 1.05 * y_hi);
  Axes coverage_axes(bottom, x_lo, x_hi, 0.0, 100.0);
  coverage_axes.set_y_ticks({0.0, 25.0, 50.0, 75.0, 100.0});

  const auto rmse = to_page(rmse_axes, s.step, s.rmse);
  const auto central = to_page(rmse_axes, s.step, s.centralized_rmse);
  const auto coverage = to_page(coverage_axes, s.step, s.coverage, 100.0);
  const std::vector<LegendEntry> legend = {
      line_entry(fmt::format("distributed (global map), final {:.4f}", last_finite(s.rmse)),
                 kRmseLine),
      line_entry(fmt::format("centralised fusion, final {:.4f}", last_finite(s.centralized_rmse)),
                 kCentralLine)};
  const std::string subtitle = run_label(data.scenario, static_cast<long long>(s.step.size()));

  return render_figure(stem, kWidth, height, [&](cairo_t* cr) {
    draw_title(cr, kWidth, "Map error and coverage against step", subtitle);
    rmse_axes.draw_grid_lines(cr);
    coverage_axes.draw_grid_lines(cr);
    cairo_save(cr);
    rmse_axes.clip(cr);
    stroke_polyline(cr, rmse, kRmseLine);
    stroke_polyline(cr, central, kCentralLine);
    cairo_restore(cr);
    cairo_save(cr);
    coverage_axes.clip(cr);
    stroke_polyline(cr, coverage, kCoverageLine);
    cairo_restore(cr);
    rmse_axes.draw_frame(cr);
    rmse_axes.draw_x_axis(cr, "", false);
    rmse_axes.draw_y_axis(cr, "RMSE");
    coverage_axes.draw_frame(cr);
    coverage_axes.draw_x_axis(cr, "step");
    coverage_axes.draw_y_axis(cr, "coverage (%)");
    draw_legend_in_free_corner(cr, rmse_axes, legend, {rmse, central});
  });
}

}  // namespace flockmap::plot
