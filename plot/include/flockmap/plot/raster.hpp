#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

namespace flockmap::plot {

/// A PNG read back as pixels (to check pictures).
struct Raster {
  int width = 0, height = 0;
  std::vector<std::uint32_t> argb;  ///< row-major, 0xAARRGGBB (premultiplied, as cairo keeps it)
  std::uint32_t at(int x, int y) const {
    return argb[static_cast<std::size_t>(y) * static_cast<std::size_t>(width) +
                static_cast<std::size_t>(x)];
  }
};

/// Throws std::runtime_error naming the file if it is not a readable PNG.
Raster read_png(const std::filesystem::path& file);

}  // namespace flockmap::plot
