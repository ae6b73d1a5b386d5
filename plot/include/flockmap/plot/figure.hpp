#pragma once

#include <filesystem>

namespace flockmap::plot {

/// Every picture is drawn once in points (1/72 inch) and written as SVG in those units and as
/// PNG at kPngScale pixels per point (so a 600 pt wide figure is 1200 pixels wide).
inline constexpr double kPngScale = 2.0;

/// A rectangle on the page, in points, y downwards from the top-left corner.
struct Rect {
  double x = 0.0, y = 0.0, w = 0.0, h = 0.0;
  double right() const { return x + w; }
  double bottom() const { return y + h; }
  bool contains(double px, double py) const {
    return px >= x && px <= right() && py >= y && py <= bottom();
  }
};

/// A picture written: its two files and its size.
struct Picture {
  std::filesystem::path png, svg;
  double width = 0.0, height = 0.0;   ///< points (the SVG's width and height)
  int png_width = 0, png_height = 0;  ///< pixels: ceil(points * kPngScale)
};

}  // namespace flockmap::plot
