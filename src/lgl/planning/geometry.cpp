#include "lgl/planning/geometry.hpp"

#include <cmath>

namespace lgl::planning {

bool boxes_overlap(const OrientedBox& a, double ca, double sa, const OrientedBox& b, double cb,
                   double sb) {
  const double dx = b.cx - a.cx, dy = b.cy - a.cy;
  const double ra = 0.5 * std::hypot(a.length, a.width), rb = 0.5 * std::hypot(b.length, b.width);
  if (dx * dx + dy * dy > (ra + rb) * (ra + rb)) return false;
  const double ha = 0.5 * a.length, wa = 0.5 * a.width, hb = 0.5 * b.length, wb = 0.5 * b.width;
  // Axes: a's length/width directions, then b's. Projection radius of a box on unit axis (ux, uy)
  // is h |u . d| + w |u . n| with d = (c, s) its heading and n = (-s, c).
  const double axes[4][2] = {{ca, sa}, {-sa, ca}, {cb, sb}, {-sb, cb}};
  for (const auto& u : axes) {
    const double proj_a = ha * std::abs(u[0] * ca + u[1] * sa) + wa * std::abs(-u[0] * sa + u[1] * ca);
    const double proj_b = hb * std::abs(u[0] * cb + u[1] * sb) + wb * std::abs(-u[0] * sb + u[1] * cb);
    const double dist = std::abs(u[0] * dx + u[1] * dy);
    if (dist > proj_a + proj_b) return false;
  }
  return true;
}

bool boxes_overlap(const OrientedBox& a, const OrientedBox& b) {
  return boxes_overlap(a, std::cos(a.heading), std::sin(a.heading), b, std::cos(b.heading),
                       std::sin(b.heading));
}

}  // namespace lgl::planning
