#include "lgl/planning/trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace lgl::planning {

TrajectoryPoint state_at(const Trajectory& trajectory, double t) {
  const std::vector<TrajectoryPoint>& pts = trajectory.points;
  const auto after = std::upper_bound(pts.begin(), pts.end(), t,
                                      [](double time, const TrajectoryPoint& p) { return time < p.t; });
  if (after == pts.begin() || after == pts.end()) {
    TrajectoryPoint edge = after == pts.begin() ? pts.front() : pts.back();
    edge.t = t;
    return edge;
  }
  const TrajectoryPoint& a = *(after - 1);
  const TrajectoryPoint& b = *after;
  const double u = (t - a.t) / (b.t - a.t);  // b.t > a.t: upper_bound found b.t > t >= a.t
  const auto lerp = [u](double from, double to) { return from + u * (to - from); };
  TrajectoryPoint q;
  q.t = t;
  q.x = lerp(a.x, b.x);
  q.y = lerp(a.y, b.y);
  q.heading = a.heading + u * std::remainder(b.heading - a.heading, 2.0 * std::numbers::pi);
  q.speed = lerp(a.speed, b.speed);
  q.acceleration = lerp(a.acceleration, b.acceleration);
  q.curvature = lerp(a.curvature, b.curvature);
  q.s = lerp(a.s, b.s);
  q.l = lerp(a.l, b.l);
  return q;
}

}  // namespace lgl::planning
