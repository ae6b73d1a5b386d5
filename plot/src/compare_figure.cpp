#include "flockmap/plot/compare_figure.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "axes.hpp"
#include "canvas.hpp"

namespace flockmap::plot {

namespace {

constexpr double kWidth = 680.0;
constexpr double kMargin = 12.0;
constexpr double kPanelTitleRoom = 18.0;
constexpr double kPanelGap = 18.0;
constexpr double kRowPitch = 22.0;
constexpr double kBarHeight = 13.0;
constexpr double kBelowRoom = 36.0;

struct Measure {
  std::string title, axis;
  double CompareRow::*value;
  double factor;  // to the unit shown
  const char* format;
};

}  // namespace

Picture write_compare_figure(const std::vector<CompareRow>& rows, const std::string& subtitle,
                             const std::filesystem::path& stem) {
  const std::vector<Measure> measures = {
      {"RMSE", "RMSE", &CompareRow::rmse, 1.0, "{:.4f}"},
      {"Max error", "max |estimate \u2212 truth|", &CompareRow::max_error, 1.0, "{:.3f}"},
      {"Coverage", "coverage (%)", &CompareRow::coverage, 100.0, "{:.1f}"},
  };
  ScratchContext scratch;
  double label_room = 0.0;
  for (const auto& r : rows) {
    label_room = std::max(label_room, text_width(scratch.get(), r.variant, TextStyle{kLabelSize}));
  }
  label_room += 8.0;
  const double panel_w =
      (kWidth - 2.0 * kMargin - label_room - kPanelGap * static_cast<double>(measures.size() - 1)) /
      static_cast<double>(measures.size());
  const double panel_h = kRowPitch * static_cast<double>(std::max<std::size_t>(rows.size(), 1));
  const double height = std::ceil(kTitleRoom + kPanelTitleRoom + panel_h + kBelowRoom + kMargin);
  const auto n = static_cast<double>(rows.size());

  return render_figure(stem, kWidth, height, [&](cairo_t* cr) {
    draw_title(cr, kWidth, "Fusion variants: map error and coverage", subtitle);
    for (std::size_t m = 0; m < measures.size(); ++m) {
      const Measure& ms = measures[m];
      double hi = 0.0;
      for (const auto& r : rows) {
        const double v = ms.factor * (r.*ms.value);
        if (std::isfinite(v)) hi = std::max(hi, v);
      }
      if (!(hi > 0.0)) hi = 1.0;
      const Rect area{kMargin + label_room + static_cast<double>(m) * (panel_w + kPanelGap),
                      kTitleRoom + kPanelTitleRoom, panel_w, panel_h};
      // room right of the longest bar for its value
      Axes axes(area, 0.0, 1.32 * hi, 0.0, n);
      axes.set_y_ticks({});
      axes.set_x_ticks(nice_ticks(0.0, 1.32 * hi, 3));
      axes.draw_grid_lines(cr);
      for (std::size_t i = 0; i < rows.size(); ++i) {
        const double v = ms.factor * (rows[i].*ms.value);
        const double y_mid = area.y + (static_cast<double>(i) + 0.5) * kRowPitch;
        const Rgb colour =
            viridis(rows.size() > 1 ? 0.12 + 0.76 * static_cast<double>(i) / (n - 1) : 0.3);
        if (std::isfinite(v)) {
          cairo_rectangle(cr, area.x, y_mid - 0.5 * kBarHeight, axes.px(v) - area.x, kBarHeight);
          set_colour(cr, colour);
          cairo_fill(cr);
          draw_text(cr, fmt::format(ms.format, v), axes.px(v) + 3.0, y_mid, 0.0, 0.5,
                    TextStyle{kTickSize});
        } else {
          draw_text(cr, "n/a", area.x + 3.0, y_mid, 0.0, 0.5, TextStyle{kTickSize});
        }
        if (m == 0) {
          draw_text(cr, rows[i].variant, area.x - 8.0, y_mid, 1.0, 0.5, TextStyle{kLabelSize});
        }
      }
      axes.draw_frame(cr);
      axes.draw_x_axis(cr, ms.axis);
      draw_text(cr, ms.title, area.x, kTitleRoom, 0.0, 0.0, TextStyle{kPanelTitleSize, true});
    }
  });
}

}  // namespace flockmap::plot
