#pragma once
// Drawing primitives over cairo shared by every picture (private to flockmap_plot).

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <cairo.h>

#include "flockmap/core/types.hpp"
#include "flockmap/plot/colour_map.hpp"
#include "flockmap/plot/figure.hpp"

namespace flockmap::plot {

/// Runs `draw` twice, on a white page of width x height points: into STEM.png (kPngScale
/// pixels per point) and into STEM.svg. Throws std::runtime_error naming the file if cairo
/// cannot write it.
Picture render_figure(const std::filesystem::path& stem, double width, double height,
                      const std::function<void(cairo_t*)>& draw);

inline constexpr double kPi = 3.14159265358979323846;

/// Font sizes in points (the house figure style).
inline constexpr double kTitleSize = 12.5;
inline constexpr double kPanelTitleSize = 10.5;
inline constexpr double kLabelSize = 10.0;
inline constexpr double kTickSize = 8.5;
inline constexpr double kLegendSize = 8.5;

struct TextStyle {
  double size = kTickSize;
  bool bold = false;
  Rgb colour{0.1, 0.1, 0.1};
  bool halo = false;  ///< a white outline, to read over lines and maps
};

/// A cairo context on a tiny scratch surface, to measure text before the page exists.
class ScratchContext {
 public:
  ScratchContext();
  ~ScratchContext();
  ScratchContext(const ScratchContext&) = delete;
  ScratchContext& operator=(const ScratchContext&) = delete;
  cairo_t* get() const { return cr_; }

 private:
  cairo_surface_t* surface_;
  cairo_t* cr_;
};

/// Draws `text` so that the point (ax, ay) of its box lands on (x, y): ax = 0 / 0.5 / 1 for
/// left / centre / right, ay = 0 / 0.5 / 1 for the top / middle / baseline of capital letters.
/// `angle` turns the text counter-clockwise (radians) about (x, y).
void draw_text(cairo_t* cr, const std::string& text, double x, double y, double ax, double ay,
               const TextStyle& style, double angle = 0.0);
double text_width(cairo_t* cr, const std::string& text, const TextStyle& style);

/// The room draw_title takes at the top of a page.
inline constexpr double kTitleRoom = 46.0;
/// A bold title and, under it, a smaller subtitle (the run), centred at the top of the page.
void draw_title(cairo_t* cr, double page_width, const std::string& title,
                const std::string& subtitle);

struct LineStyle {
  Rgb colour{0.1, 0.1, 0.1};
  double width = 1.0;
  double alpha = 1.0;
  std::vector<double> dash;  ///< on, off, ... in points; empty = solid
};

void set_colour(cairo_t* cr, const Rgb& c, double alpha = 1.0);
void apply_line_style(cairo_t* cr, const LineStyle& s);

/// Strokes the polyline through `points` (page coordinates), leaving out points closer than
/// a quarter of a PNG pixel to the simplified line; a non-finite point breaks the line.
void stroke_polyline(cairo_t* cr, const std::vector<core::Vec2>& points, const LineStyle& s);

enum class Marker { circle, square, dot };
/// A marker of `size` points (diameter or side) at (x, y): open (outline in `line`, white
/// fill) unless `filled`.
void draw_marker(cairo_t* cr, Marker m, double x, double y, double size, const Rgb& colour,
                 bool filled, double line_width = 1.0);

}  // namespace flockmap::plot
