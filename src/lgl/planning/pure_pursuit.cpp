#include "lgl/planning/pure_pursuit.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace lgl::planning {
namespace {

// Smallest u in [0, 1] with |a + u (b - a) - c| = r, for a inside the circle (|a - c| < r);
// returns false if the segment never leaves the circle.
bool leave_circle(double ax, double ay, double bx, double by, double cx, double cy, double r,
                  double& u_out) {
  const double dx = bx - ax, dy = by - ay, fx = ax - cx, fy = ay - cy;
  const double A = dx * dx + dy * dy;
  if (A <= 0.0) return false;
  const double B = 2 * (fx * dx + fy * dy), C = fx * fx + fy * fy - r * r;
  const double disc = B * B - 4 * A * C;
  if (disc < 0.0) return false;
  const double u = (-B + std::sqrt(disc)) / (2 * A);
  if (u < 0.0 || u > 1.0) return false;
  u_out = u;
  return true;
}

}  // namespace

double pursuit_slip_angle(double gamma, double distance, double length) {
  // sin(gamma - beta) / d = sin(beta) / L  (chord/curvature relation of the circle: kappa = 2 sin(alpha)/d
  // with alpha = gamma - beta, and the bicycle's kappa = 2 sin(beta) / L).
  return std::atan2(std::sin(gamma), distance / length + std::cos(gamma));
}

ControlCommand pure_pursuit(const BicycleState& car, const Trajectory& trajectory, double t,
                            const PurePursuitParams& p) {
  ControlCommand cmd;
  const auto& pts = trajectory.points;
  if (pts.empty()) {
    cmd.acceleration = p.accel_min;
    cmd.target_x = car.x;
    cmd.target_y = car.y;
    return cmd;
  }
  const double ld = std::max(p.lookahead_min, p.lookahead_time * std::abs(car.speed));

  // Closest sample, then the first place after it where the polyline leaves the lookahead circle.
  std::size_t closest = 0;
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const double d = std::hypot(pts[i].x - car.x, pts[i].y - car.y);
    if (d < best) {
      best = d;
      closest = i;
    }
  }
  bool found = false;
  double tx = 0.0, ty = 0.0;
  for (std::size_t i = closest; i + 1 < pts.size() && !found; ++i) {
    const double d = std::hypot(pts[i].x - car.x, pts[i].y - car.y);
    double u;
    if (d < ld && leave_circle(pts[i].x, pts[i].y, pts[i + 1].x, pts[i + 1].y, car.x, car.y, ld, u)) {
      tx = pts[i].x + u * (pts[i + 1].x - pts[i].x);
      ty = pts[i].y + u * (pts[i + 1].y - pts[i].y);
      found = true;
    } else if (d >= ld) {
      tx = pts[i].x;
      ty = pts[i].y;
      found = true;
    }
  }
  if (!found) {
    // Past the end: continue along the last heading (the trajectory's constant-velocity tail).
    const TrajectoryPoint& last = pts.back();
    const double ex = last.x + std::cos(last.heading), ey = last.y + std::sin(last.heading);
    const double far = ld + std::hypot(last.x - car.x, last.y - car.y) + 1.0;
    double u;
    if (leave_circle(last.x, last.y, last.x + far * (ex - last.x), last.y + far * (ey - last.y),
                     car.x, car.y, ld, u)) {
      tx = last.x + u * far * (ex - last.x);
      ty = last.y + u * far * (ey - last.y);
    } else {
      tx = last.x;
      ty = last.y;
    }
  }
  cmd.target_x = tx;
  cmd.target_y = ty;
  const double dist = std::hypot(tx - car.x, ty - car.y);
  const double gamma = std::atan2(ty - car.y, tx - car.x) - car.heading;
  double beta = pursuit_slip_angle(std::atan2(std::sin(gamma), std::cos(gamma)),
                                   std::max(dist, 1e-6), p.length);
  beta = std::clamp(beta, -1.5, 1.5);
  cmd.steering = std::clamp(std::atan(2.0 * std::tan(beta)), -p.steering_max, p.steering_max);

  // Longitudinal reference at trajectory time tau (linear interpolation; constant-speed tail).
  const double tau = t - trajectory.t0;
  double rx, ry, rh, rv, ra;
  if (tau <= pts.front().t) {
    rx = pts.front().x, ry = pts.front().y, rh = pts.front().heading, rv = pts.front().speed,
    ra = pts.front().acceleration;
  } else if (tau >= pts.back().t) {
    const TrajectoryPoint& q = pts.back();
    const double extra = tau - q.t;
    rx = q.x + q.speed * std::cos(q.heading) * extra;
    ry = q.y + q.speed * std::sin(q.heading) * extra;
    rh = q.heading, rv = q.speed, ra = 0.0;
  } else {
    // state_at interpolates the heading the short way round (review 24: across +-pi the plain
    // interpolation turned the reference backwards and flipped the sign of e_lon)
    const TrajectoryPoint q = state_at(trajectory, tau);
    rx = q.x, ry = q.y, rh = q.heading, rv = q.speed, ra = q.acceleration;
  }
  const double e_lon = (rx - car.x) * std::cos(rh) + (ry - car.y) * std::sin(rh);
  const double acc = ra + p.k_speed * (rv - car.speed) + p.k_position * e_lon;
  cmd.acceleration = std::clamp(acc, p.accel_min, p.accel_max);
  return cmd;
}

}  // namespace lgl::planning
