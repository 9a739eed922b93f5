#include "lgl/viz/render.hpp"

#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>

#include "lgl/util/files.hpp"

namespace lgl::viz {
namespace {

struct SurfaceDeleter {
  void operator()(cairo_surface_t* s) const { cairo_surface_destroy(s); }
};
struct ContextDeleter {
  void operator()(cairo_t* c) const { cairo_destroy(c); }
};
using SurfacePtr = std::unique_ptr<cairo_surface_t, SurfaceDeleter>;
using ContextPtr = std::unique_ptr<cairo_t, ContextDeleter>;

void set_color(cairo_t* cr, const Color& c) {
  cairo_set_source_rgba(cr, c.r / 255.0, c.g / 255.0, c.b / 255.0, c.a / 255.0);
}

Color lighten(const Color& c) {
  // HighwayEnv's headlight colour: channel / 0.68, capped at 255.
  auto l = [](std::uint8_t v) { return static_cast<std::uint8_t>(std::min(255.0, v / 0.68)); };
  return Color{l(c.r), l(c.g), l(c.b), c.a};
}

const CarShape* find_ego(const Scene& scene) {
  for (const CarShape& c : scene.cars)
    if (c.ego) return &c;
  return nullptr;
}

void draw_car(cairo_t* cr, const CarShape& car, double px) {
  cairo_save(cr);
  cairo_translate(cr, car.x, car.y);
  cairo_rotate(cr, car.heading);
  cairo_rectangle(cr, -car.length / 2, -car.width / 2, car.length, car.width);
  set_color(cr, car.color);
  cairo_fill_preserve(cr);
  set_color(cr, colors::kOutline);
  cairo_set_line_width(cr, 1.0 / px);
  cairo_stroke(cr);
  // Two headlights (0.72 m x 0.6 m) at the front corners.
  set_color(cr, lighten(car.color));
  const double hl = 0.72, hw = 0.6;
  cairo_rectangle(cr, car.length / 2 - hl, -car.width / 2, hl, hw);
  cairo_rectangle(cr, car.length / 2 - hl, car.width / 2 - hw, hl, hw);
  cairo_fill(cr);
  cairo_restore(cr);
}

void draw_text_lines(cairo_t* cr, const std::string& text, double x, double y, double size) {
  cairo_set_font_size(cr, size);
  std::size_t start = 0;
  double row = y;
  while (start <= text.size()) {
    const std::size_t end = text.find('\n', start);
    const std::string line = text.substr(start, end == std::string::npos ? std::string::npos : end - start);
    cairo_move_to(cr, x, row);
    cairo_show_text(cr, line.c_str());
    row += size * 1.25;
    if (end == std::string::npos) break;
    start = end + 1;
  }
}

}  // namespace

Point camera_origin(const Scene& scene, const Camera& camera) {
  const CarShape* ego = find_ego(scene);
  const double ex = ego ? ego->x : 0.0;
  const double road_mid = scene.first_lane_y + 0.5 * (scene.lanes_count - 1) * scene.lane_width;
  const double ey = (camera.follow_y && ego) ? ego->y : road_mid;
  return Point{ex - camera.ego_screen_x * camera.width / camera.px_per_m,
               ey - 0.5 * camera.height / camera.px_per_m};
}

Point world_to_pixel(const Point& world, const Point& origin, const Camera& camera) {
  return Point{std::floor((world.x - origin.x) * camera.px_per_m),
               std::floor((world.y - origin.y) * camera.px_per_m)};
}

Image render(const Scene& scene, const Camera& camera) {
  if (camera.width <= 0 || camera.height <= 0 || !(camera.px_per_m > 0.0))
    throw std::invalid_argument("viz::render: camera needs width, height and px_per_m > 0");
  SurfacePtr surface(cairo_image_surface_create(CAIRO_FORMAT_RGB24, camera.width, camera.height));
  if (cairo_surface_status(surface.get()) != CAIRO_STATUS_SUCCESS)
    throw std::runtime_error("viz::render: cannot create a cairo surface");
  ContextPtr ctx(cairo_create(surface.get()));
  cairo_t* cr = ctx.get();

  set_color(cr, colors::kRoad);
  cairo_paint(cr);

  const Point origin = camera_origin(scene, camera);
  const double px = camera.px_per_m;
  const double view_w = camera.width / px;
  cairo_save(cr);
  cairo_scale(cr, px, px);
  cairo_translate(cr, -origin.x, -origin.y);

  // Lane markings: continuous outer edges, 3 m stripes every 4.33 m between lanes (HighwayEnv).
  set_color(cr, colors::kLine);
  cairo_set_line_width(cr, std::max(std::floor(0.3 * px), 1.0) / px);
  const double x0 = origin.x, x1 = origin.x + view_w;
  for (int k = 0; k <= scene.lanes_count; ++k) {
    const double y = scene.first_lane_y + (k - 0.5) * scene.lane_width;
    if (k == 0 || k == scene.lanes_count) {
      cairo_move_to(cr, x0, y);
      cairo_line_to(cr, x1, y);
    } else {
      const double period = 4.33, stripe = 3.0;
      for (double xs = std::floor(x0 / period) * period; xs < x1; xs += period) {
        cairo_move_to(cr, xs, y);
        cairo_line_to(cr, xs + stripe, y);
      }
    }
  }
  cairo_stroke(cr);

  for (const AreaOverlay& a : scene.areas) {
    if (a.polygon.size() < 2) continue;
    cairo_move_to(cr, a.polygon[0].x, a.polygon[0].y);
    for (std::size_t i = 1; i < a.polygon.size(); ++i) cairo_line_to(cr, a.polygon[i].x, a.polygon[i].y);
    cairo_close_path(cr);
    set_color(cr, a.fill);
    cairo_fill_preserve(cr);
    set_color(cr, a.outline);
    cairo_set_line_width(cr, 1.0 / px);
    cairo_stroke(cr);
  }

  if (scene.trajectory.size() >= 2) {
    cairo_move_to(cr, scene.trajectory[0].x, scene.trajectory[0].y);
    for (std::size_t i = 1; i < scene.trajectory.size(); ++i)
      cairo_line_to(cr, scene.trajectory[i].x, scene.trajectory[i].y);
    set_color(cr, scene.trajectory_color);
    cairo_set_line_width(cr, 2.0 / px);
    cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
    cairo_stroke(cr);
  }

  for (const CarShape& c : scene.cars)
    if (!c.ego) draw_car(cr, c, px);
  for (const CarShape& c : scene.cars)
    if (c.ego) draw_car(cr, c, px);
  cairo_restore(cr);

  // Labels and text in pixel space so their size does not depend on the scale.
  cairo_select_font_face(cr, "monospace", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  set_color(cr, colors::kText);
  for (const AreaOverlay& a : scene.areas) {
    if (a.label.empty() || a.polygon.empty()) continue;
    draw_text_lines(cr, a.label, (a.polygon[0].x - origin.x) * px + 2, (a.polygon[0].y - origin.y) * px - 2, 10);
  }
  for (const CarShape& c : scene.cars) {
    if (c.label.empty()) continue;
    draw_text_lines(cr, c.label, (c.x - c.length / 2 - origin.x) * px,
                    (c.y - c.width / 2 - origin.y) * px - 2, 9);
  }
  if (!scene.text.empty()) draw_text_lines(cr, scene.text, 5, 13, 12);

  cairo_surface_flush(surface.get());
  Image img;
  img.width = camera.width;
  img.height = camera.height;
  img.rgb.resize(static_cast<std::size_t>(camera.width) * camera.height * 3);
  const unsigned char* data = cairo_image_surface_get_data(surface.get());
  const int stride = cairo_image_surface_get_stride(surface.get());
  for (int y = 0; y < camera.height; ++y) {
    const auto* row = reinterpret_cast<const std::uint32_t*>(data + static_cast<std::size_t>(y) * stride);
    std::uint8_t* out = &img.rgb[static_cast<std::size_t>(y) * camera.width * 3];
    for (int x = 0; x < camera.width; ++x) {
      const std::uint32_t p = row[x];  // native-endian 0x00RRGGBB
      out[3 * x] = static_cast<std::uint8_t>(p >> 16);
      out[3 * x + 1] = static_cast<std::uint8_t>(p >> 8);
      out[3 * x + 2] = static_cast<std::uint8_t>(p);
    }
  }
  return img;
}

std::string encode_png(const Image& image, const std::string& path) {
  if (image.width <= 0 || image.height <= 0 ||
      image.rgb.size() != static_cast<std::size_t>(image.width) * image.height * 3)
    throw std::invalid_argument("viz::write_png: " + path + ": image size does not match its data");
  SurfacePtr surface(cairo_image_surface_create(CAIRO_FORMAT_RGB24, image.width, image.height));
  if (cairo_surface_status(surface.get()) != CAIRO_STATUS_SUCCESS)
    throw std::runtime_error("viz::write_png: " + path + ": cannot create a cairo surface");
  cairo_surface_flush(surface.get());
  unsigned char* data = cairo_image_surface_get_data(surface.get());
  const int stride = cairo_image_surface_get_stride(surface.get());
  for (int y = 0; y < image.height; ++y) {
    auto* row = reinterpret_cast<std::uint32_t*>(data + static_cast<std::size_t>(y) * stride);
    for (int x = 0; x < image.width; ++x) {
      const std::uint8_t* p = image.at(x, y);
      row[x] = (std::uint32_t{p[0]} << 16) | (std::uint32_t{p[1]} << 8) | p[2];
    }
  }
  cairo_surface_mark_dirty(surface.get());
  // Encoded in memory, so that write_png writes it through the one output helper (whole or not at all; the
  // process's own stdout through its descriptor) and a caller can hold it until its other outputs are done.
  std::string png;
  const auto append = [](void* closure, const unsigned char* bytes, unsigned int n) {
    static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(bytes), n);
    return CAIRO_STATUS_SUCCESS;
  };
  if (cairo_surface_write_to_png_stream(surface.get(), append, &png) != CAIRO_STATUS_SUCCESS)
    throw std::runtime_error(path + ": cannot encode the PNG (cairo)");
  return png;
}

void write_png(const Image& image, const std::string& path) { write_file_atomically(path, encode_png(image, path)); }

Image read_png(const std::string& path) {
  SurfacePtr surface(cairo_image_surface_create_from_png(path.c_str()));
  if (cairo_surface_status(surface.get()) != CAIRO_STATUS_SUCCESS)
    throw std::runtime_error("viz::read_png: cannot read " + path);
  // Normalise to RGB24 so the pixel layout is known whatever the file's format.
  const int w = cairo_image_surface_get_width(surface.get());
  const int h = cairo_image_surface_get_height(surface.get());
  SurfacePtr rgb(cairo_image_surface_create(CAIRO_FORMAT_RGB24, w, h));
  ContextPtr cr(cairo_create(rgb.get()));
  cairo_set_source_surface(cr.get(), surface.get(), 0, 0);
  cairo_paint(cr.get());
  cairo_surface_flush(rgb.get());
  Image img;
  img.width = w;
  img.height = h;
  img.rgb.resize(static_cast<std::size_t>(w) * h * 3);
  const unsigned char* data = cairo_image_surface_get_data(rgb.get());
  const int stride = cairo_image_surface_get_stride(rgb.get());
  for (int y = 0; y < h; ++y) {
    const auto* row = reinterpret_cast<const std::uint32_t*>(data + static_cast<std::size_t>(y) * stride);
    for (int x = 0; x < w; ++x) {
      std::uint8_t* out = &img.rgb[(static_cast<std::size_t>(y) * w + x) * 3];
      out[0] = static_cast<std::uint8_t>(row[x] >> 16);
      out[1] = static_cast<std::uint8_t>(row[x] >> 8);
      out[2] = static_cast<std::uint8_t>(row[x]);
    }
  }
  return img;
}

}  // namespace lgl::viz
