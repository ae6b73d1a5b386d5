#include "flockmap/plot/raster.hpp"

#include <cairo.h>

#include <cstring>
#include <stdexcept>

namespace flockmap::plot {

Raster read_png(const std::filesystem::path& file) {
  cairo_surface_t* s = cairo_image_surface_create_from_png(file.c_str());
  const cairo_status_t status = cairo_surface_status(s);
  if (status != CAIRO_STATUS_SUCCESS) {
    cairo_surface_destroy(s);
    throw std::runtime_error(file.string() +
                             ": not a readable PNG: " + cairo_status_to_string(status));
  }
  cairo_surface_flush(s);
  Raster r;
  r.width = cairo_image_surface_get_width(s);
  r.height = cairo_image_surface_get_height(s);
  const int stride = cairo_image_surface_get_stride(s);
  const unsigned char* data = cairo_image_surface_get_data(s);
  const cairo_format_t format = cairo_image_surface_get_format(s);
  r.argb.resize(static_cast<std::size_t>(r.width) * static_cast<std::size_t>(r.height));
  for (int y = 0; y < r.height; ++y) {
    std::memcpy(&r.argb[static_cast<std::size_t>(y) * static_cast<std::size_t>(r.width)],
                data + static_cast<std::ptrdiff_t>(y) * stride,
                static_cast<std::size_t>(r.width) * sizeof(std::uint32_t));
  }
  if (format == CAIRO_FORMAT_RGB24) {
    for (auto& p : r.argb) p |= 0xff000000u;
  }
  cairo_surface_destroy(s);
  if (format != CAIRO_FORMAT_ARGB32 && format != CAIRO_FORMAT_RGB24) {
    throw std::runtime_error(file.string() + ": unexpected PNG pixel format");
  }
  return r;
}

}  // namespace flockmap::plot
