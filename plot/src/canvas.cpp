#include "canvas.hpp"

#include <cairo-svg.h>

#include <cmath>
#include <memory>
#include <stdexcept>

#include "flockmap/plot/simplify.hpp"

namespace flockmap::plot {

namespace {

struct SurfaceDeleter {
  void operator()(cairo_surface_t* s) const { cairo_surface_destroy(s); }
};
struct ContextDeleter {
  void operator()(cairo_t* c) const { cairo_destroy(c); }
};
using Surface = std::unique_ptr<cairo_surface_t, SurfaceDeleter>;
using Context = std::unique_ptr<cairo_t, ContextDeleter>;

void check(cairo_status_t status, const std::filesystem::path& file) {
  if (status != CAIRO_STATUS_SUCCESS) {
    throw std::runtime_error(file.string() +
                             ": cannot write the picture: " + cairo_status_to_string(status));
  }
}

void draw_page(cairo_t* cr, double width, double height,
               const std::function<void(cairo_t*)>& draw) {
  cairo_set_source_rgb(cr, 1.0, 1.0, 1.0);
  cairo_rectangle(cr, 0.0, 0.0, width, height);
  cairo_fill(cr);
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  draw(cr);
}

void select_font(cairo_t* cr, const TextStyle& style) {
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL,
                         style.bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, style.size);
}

// Height of a capital letter as a fraction of the font size (DejaVu Sans, the usual
// "sans-serif"; close enough for other sans fonts).
constexpr double kCapHeight = 0.73;

}  // namespace

ScratchContext::ScratchContext()
    : surface_(cairo_image_surface_create(CAIRO_FORMAT_RGB24, 1, 1)), cr_(cairo_create(surface_)) {}

ScratchContext::~ScratchContext() {
  cairo_destroy(cr_);
  cairo_surface_destroy(surface_);
}

Picture render_figure(const std::filesystem::path& stem, double width, double height,
                      const std::function<void(cairo_t*)>& draw) {
  Picture picture;
  picture.png = stem.string() + ".png";
  picture.svg = stem.string() + ".svg";
  picture.width = width;
  picture.height = height;
  picture.png_width = static_cast<int>(std::ceil(width * kPngScale));
  picture.png_height = static_cast<int>(std::ceil(height * kPngScale));
  const std::filesystem::path& png = picture.png;
  const std::filesystem::path& svg = picture.svg;
  {
    const int w = picture.png_width;
    const int h = picture.png_height;
    Surface surface(cairo_image_surface_create(CAIRO_FORMAT_RGB24, w, h));
    check(cairo_surface_status(surface.get()), png);
    Context cr(cairo_create(surface.get()));
    cairo_scale(cr.get(), kPngScale, kPngScale);
    draw_page(cr.get(), width, height, draw);
    check(cairo_status(cr.get()), png);
    cairo_surface_flush(surface.get());
    check(cairo_surface_write_to_png(surface.get(), png.c_str()), png);
  }
  {
    Surface surface(cairo_svg_surface_create(svg.c_str(), width, height));
    check(cairo_surface_status(surface.get()), svg);
    cairo_svg_surface_restrict_to_version(surface.get(), CAIRO_SVG_VERSION_1_1);
    Context cr(cairo_create(surface.get()));
    draw_page(cr.get(), width, height, draw);
    check(cairo_status(cr.get()), svg);
    cr.reset();
    cairo_surface_finish(surface.get());
    check(cairo_surface_status(surface.get()), svg);
  }
  return picture;
}

void draw_text(cairo_t* cr, const std::string& text, double x, double y, double ax, double ay,
               const TextStyle& style, double angle) {
  if (text.empty()) return;
  cairo_save(cr);
  select_font(cr, style);
  cairo_text_extents_t ext;
  cairo_text_extents(cr, text.c_str(), &ext);
  const double cap = kCapHeight * style.size;
  cairo_translate(cr, x, y);
  cairo_rotate(cr, -angle);
  cairo_move_to(cr, -ax * ext.x_advance, cap * (1.0 - ay));
  if (style.halo) {
    cairo_text_path(cr, text.c_str());
    cairo_set_source_rgba(cr, 1.0, 1.0, 1.0, 0.85);
    cairo_set_line_width(cr, 2.4);
    cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
    cairo_stroke_preserve(cr);
    set_colour(cr, style.colour);
    cairo_fill(cr);
  } else {
    set_colour(cr, style.colour);
    cairo_show_text(cr, text.c_str());
  }
  cairo_new_path(cr);
  cairo_restore(cr);
}

void draw_title(cairo_t* cr, double page_width, const std::string& title,
                const std::string& subtitle) {
  draw_text(cr, title, 0.5 * page_width, 9.0, 0.5, 0.0, TextStyle{kTitleSize, true});
  draw_text(cr, subtitle, 0.5 * page_width, 9.0 + kTitleSize + 5.0, 0.5, 0.0,
            TextStyle{kLabelSize - 0.5, false, {0.3, 0.3, 0.3}});
}

double text_width(cairo_t* cr, const std::string& text, const TextStyle& style) {
  cairo_save(cr);
  select_font(cr, style);
  cairo_text_extents_t ext;
  cairo_text_extents(cr, text.c_str(), &ext);
  cairo_restore(cr);
  return ext.x_advance;
}

void set_colour(cairo_t* cr, const Rgb& c, double alpha) {
  if (alpha >= 1.0) {
    cairo_set_source_rgb(cr, c.r, c.g, c.b);
  } else {
    cairo_set_source_rgba(cr, c.r, c.g, c.b, alpha);
  }
}

void apply_line_style(cairo_t* cr, const LineStyle& s) {
  set_colour(cr, s.colour, s.alpha);
  cairo_set_line_width(cr, s.width);
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  cairo_set_line_cap(cr, s.dash.empty() ? CAIRO_LINE_CAP_ROUND : CAIRO_LINE_CAP_BUTT);
  cairo_set_dash(cr, s.dash.empty() ? nullptr : s.dash.data(), static_cast<int>(s.dash.size()),
                 0.0);
}

void stroke_polyline(cairo_t* cr, const std::vector<core::Vec2>& points, const LineStyle& s) {
  constexpr double kTolerance = 0.25 / kPngScale;  // a quarter of a PNG pixel, in points
  cairo_save(cr);
  apply_line_style(cr, s);
  std::vector<core::Vec2> run;
  auto flush = [&]() {
    if (run.size() >= 2) {
      const auto keep = simplify_polyline(run, kTolerance);
      cairo_move_to(cr, run[keep.front()].x(), run[keep.front()].y());
      for (std::size_t i = 1; i < keep.size(); ++i) {
        cairo_line_to(cr, run[keep[i]].x(), run[keep[i]].y());
      }
    }
    run.clear();
  };
  for (const auto& p : points) {
    if (std::isfinite(p.x()) && std::isfinite(p.y())) {
      run.push_back(p);
    } else {
      flush();
    }
  }
  flush();
  cairo_stroke(cr);
  cairo_restore(cr);
}

void draw_marker(cairo_t* cr, Marker m, double x, double y, double size, const Rgb& colour,
                 bool filled, double line_width) {
  cairo_save(cr);
  cairo_set_dash(cr, nullptr, 0, 0.0);
  cairo_new_path(cr);
  switch (m) {
    case Marker::circle:
    case Marker::dot:
      cairo_arc(cr, x, y, 0.5 * size, 0.0, 2.0 * kPi);
      break;
    case Marker::square:
      cairo_rectangle(cr, x - 0.5 * size, y - 0.5 * size, size, size);
      break;
  }
  if (filled || m == Marker::dot) {
    set_colour(cr, colour);
    cairo_fill_preserve(cr);
  } else {
    set_colour(cr, Rgb{1.0, 1.0, 1.0});
    cairo_fill_preserve(cr);
  }
  if (m != Marker::dot) {
    set_colour(cr, filled ? Rgb{0.1, 0.1, 0.1} : colour);
    cairo_set_line_width(cr, line_width);
    cairo_stroke(cr);
  }
  cairo_new_path(cr);
  cairo_restore(cr);
}

}  // namespace flockmap::plot
