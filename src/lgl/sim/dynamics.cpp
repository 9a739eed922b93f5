// Pure building blocks of the highway simulator; operation order follows HighwayEnv for bit fidelity.
#include "lgl/sim/dynamics.hpp"

#include <algorithm>
#include <limits>

namespace lgl::sim {

double py_mod(double a, double b) {
  double m = std::fmod(a, b);
  if (m != 0.0 && ((b < 0.0) != (m < 0.0))) m += b;
  return m;
}

double py_floordiv(double a, double b) {
  // CPython Objects/floatobject.c, float_floor_div via _float_div_mod (b != 0, finite)
  double mod = std::fmod(a, b);
  double div = (a - mod) / b;  // exact up to rounding: a - mod is a multiple of b
  if (mod != 0.0 && ((b < 0.0) != (mod < 0.0))) div -= 1.0;
  if (div == 0.0) return std::copysign(0.0, a / b);
  double floordiv = std::floor(div);
  if (div - floordiv > 0.5) floordiv += 1.0;  // div is within rounding of an integer: take the nearest
  return floordiv;
}

double wrap_to_pi(double x) { return py_mod(x + kPi, 2.0 * kPi) - kPi; }

double not_zero(double x, double eps) {
  if (std::abs(x) > eps) return x;
  return x >= 0.0 ? eps : -eps;
}

void bicycle_step(Kinematics& k, double acceleration, double steering, double dt, double length) {
  // Exact fast paths for the common straight case (atan 0 = 0, cos 0 = 1, sin 0 = 0): same values, cheaper.
  const double beta = steering == 0.0 ? 0.0 : std::atan(0.5 * std::tan(steering));
  const double course = k.heading + beta;
  double c, s;
  cos_sin(course, c, s);
  k.x += k.speed * c * dt;
  k.y += k.speed * s * dt;
  k.heading += k.speed * (beta == 0.0 ? 0.0 : std::sin(beta)) / (length / 2.0) * dt;
  k.speed += acceleration * dt;
}

double lane_steering_control(double y, double heading, double speed, double lane_y, double length) {
  constexpr double kp_lateral = 1.0 / 0.6;
  constexpr double kp_heading = 1.0 / 0.2;
  constexpr double max_steering = kPi / 3.0;
  const double r = y - lane_y;
  const double lateral_speed_command = -kp_lateral * r;
  const double heading_command = std::asin(std::clamp(lateral_speed_command / not_zero(speed), -1.0, 1.0));
  const double heading_ref = 0.0 + std::clamp(heading_command, -kPi / 4.0, kPi / 4.0);
  const double heading_rate_command = kp_heading * wrap_to_pi(heading_ref - heading);
  const double slip = std::asin(std::clamp(length / 2.0 / not_zero(speed) * heading_rate_command, -1.0, 1.0));
  const double steering = std::atan(2.0 * std::tan(slip));
  return std::clamp(steering, -max_steering, max_steering);
}

double idm_desired_gap(const IdmParams& p, double v, double dv) {
  const double ab = -p.comfort_acc_max * p.comfort_acc_min;
  return p.distance_wanted + v * p.time_wanted + v * dv / (2.0 * std::sqrt(ab));
}

double idm_acceleration(const IdmParams& p, double delta, double v, double v0, bool has_front, double d, double dv) {
  double acc = p.comfort_acc_max * (1.0 - std::pow(std::max(v, 0.0) / std::abs(not_zero(v0)), delta));
  if (has_front) {
    const double ratio = idm_desired_gap(p, v, dv) / not_zero(d);
    acc -= p.comfort_acc_max * (ratio * ratio);
  }
  return acc;
}

Polygon vehicle_polygon(double x, double y, double heading, double length, double width) {
  double c, s;
  cos_sin(heading, c, s);
  const double px[4] = {-length / 2.0, -length / 2.0, length / 2.0, length / 2.0};
  const double py[4] = {-width / 2.0, width / 2.0, width / 2.0, -width / 2.0};
  Polygon poly{};
  for (int i = 0; i < 4; ++i) {
    poly[i][0] = (c * px[i] + (-s) * py[i]) + x;
    poly[i][1] = (s * px[i] + c * py[i]) + y;
  }
  poly[4] = poly[0];
  return poly;
}

namespace {
void project(const Polygon& poly, double nx, double ny, double& lo, double& hi) {
  lo = hi = poly[0][0] * nx + poly[0][1] * ny;
  for (int i = 1; i < 5; ++i) {
    const double p = poly[i][0] * nx + poly[i][1] * ny;
    if (p < lo) lo = p;
    if (p > hi) hi = p;
  }
}
double interval_distance(double min_a, double max_a, double min_b, double max_b) {
  return min_a < min_b ? min_b - max_a : min_a - max_b;
}
}  // namespace

CollisionTest polygons_intersecting(const Polygon& a, const Polygon& b, double dax, double day, double dbx, double dby) {
  bool intersecting = true;
  bool will_intersect = true;
  double min_distance = std::numeric_limits<double>::infinity();
  double axis_x = 0.0, axis_y = 0.0;
  const Polygon* polys[2] = {&a, &b};
  const double ddx = dax - dbx;
  const double ddy = day - dby;
  for (const Polygon* poly : polys) {
    for (int e = 0; e < 4; ++e) {
      const auto& p1 = (*poly)[e];
      const auto& p2 = (*poly)[e + 1];
      double nx = -p2[1] + p1[1];
      double ny = p2[0] - p1[0];
      const double norm = std::sqrt(nx * nx + ny * ny);
      nx /= norm;
      ny /= norm;
      double min_a, max_a, min_b, max_b;
      project(a, nx, ny, min_a, max_a);
      project(b, nx, ny, min_b, max_b);
      if (interval_distance(min_a, max_a, min_b, max_b) > 0.0) intersecting = false;
      const double vp = nx * ddx + ny * ddy;
      if (vp < 0.0) {
        min_a += vp;
      } else {
        max_a += vp;
      }
      const double distance = interval_distance(min_a, max_a, min_b, max_b);
      if (distance > 0.0) will_intersect = false;
      if (!intersecting && !will_intersect) break;
      if (std::abs(distance) < min_distance) {
        min_distance = std::abs(distance);
        // Centres as numpy's mean of the 4 distinct corners.
        const double cax = (((a[0][0] + a[1][0]) + a[2][0]) + a[3][0]) / 4.0;
        const double cay = (((a[0][1] + a[1][1]) + a[2][1]) + a[3][1]) / 4.0;
        const double cbx = (((b[0][0] + b[1][0]) + b[2][0]) + b[3][0]) / 4.0;
        const double cby = (((b[0][1] + b[1][1]) + b[2][1]) + b[3][1]) / 4.0;
        const double dx = cax - cbx;
        const double dy = cay - cby;
        if (dx * nx + dy * ny > 0.0) {
          axis_x = nx;
          axis_y = ny;
        } else {
          axis_x = -nx;
          axis_y = -ny;
        }
      }
    }
  }
  CollisionTest r;
  r.intersecting = intersecting;
  r.will_intersect = will_intersect;
  if (will_intersect) {
    r.tx = min_distance * axis_x;
    r.ty = min_distance * axis_y;
  }
  return r;
}

}  // namespace lgl::sim
