#include "lgl/planning/frenet.hpp"

#include <algorithm>
#include <cmath>

namespace lgl::planning {

FrenetState StraightReferenceLine::to_frenet(const CartesianState& c) const {
  // Velocity and acceleration vectors of the point mass: tangential a along the heading,
  // normal v^2 kappa to its left-hand side in the (x, y) frame (towards +heading).
  const double ch = std::cos(c.heading), sh = std::sin(c.heading);
  const double an = c.speed * c.speed * c.curvature;
  FrenetState f;
  f.s = c.x - x0_;
  f.l = c.y - y_ref_;
  f.s_d = c.speed * ch;
  f.l_d = c.speed * sh;
  f.s_dd = c.acceleration * ch - an * sh;
  f.l_dd = c.acceleration * sh + an * ch;
  return f;
}

CartesianState StraightReferenceLine::to_cartesian(const FrenetState& f) const {
  CartesianState c;
  c.x = f.s + x0_;
  c.y = f.l + y_ref_;
  const double v = std::hypot(f.s_d, f.l_d);
  c.speed = v;
  if (v < 1e-9) {
    // At rest: the direction of motion is undefined; use that of the line, and the acceleration's
    // direction carries no curvature.
    c.heading = 0.0;
    c.acceleration = std::hypot(f.s_dd, f.l_dd);
    c.curvature = 0.0;
    return c;
  }
  c.heading = std::atan2(f.l_d, f.s_d);
  c.acceleration = (f.s_d * f.s_dd + f.l_d * f.l_dd) / v;
  c.curvature = (f.s_d * f.l_dd - f.l_d * f.s_dd) / (v * v * v);
  return c;
}

int RoadGeometry::lane_of_l(double l) const {
  // bands (k w, (k+1) w]: a boundary goes to the lower index, as sim::Road::lane_at (HighwayEnv's argmin)
  const int k = static_cast<int>(std::ceil(l / lane_width)) - 1;
  return std::clamp(k, 0, lanes_count - 1);
}

}  // namespace lgl::planning
