#include "lgl/agents/rss_check.hpp"

#include <cmath>

namespace lgl::agents {

namespace {
// Does the lateral extent [y - w/2, y + w/2] overlap the band of the lane holding y_other?
bool shares_lane(const sim::Road& road, double y_ego, double ego_width, double y_other) {
  const double centre = road.lane_center_y(road.lane_at(y_other));
  return std::abs(y_ego - centre) < 0.5 * (road.lane_width + ego_width);
}
}  // namespace

bool keeps_rss_front(const planning::Trajectory& traj, std::span<const planning::Obstacle> obstacles,
                     const sim::Road& road, const htsl::RssParams& rss, double ego_length, double ego_width,
                     double extra_gap) {
  if (traj.points.size() < 2) return true;
  const planning::TrajectoryPoint& p0 = traj.points.front();
  for (const planning::Obstacle& o : obstacles) {
    const double vx = o.speed * std::cos(o.heading);
    const double vy = o.speed * std::sin(o.heading);
    const double half = 0.5 * (o.length + ego_length);
    auto margin_at = [&](const planning::TrajectoryPoint& p, bool& relevant) {
      const double dt = p.t - p0.t;
      const double xo = o.x + vx * dt, yo = o.y + vy * dt;
      relevant = xo >= p.x && shares_lane(road, p.y, ego_width, yo);
      return (xo - p.x - half) - htsl::rss_distance(vx, p.speed * std::cos(p.heading), rss) - extra_gap;
    };
    bool relevant0 = false;
    const double m0 = margin_at(p0, relevant0);
    const double floor = relevant0 && m0 < 0.0 ? m0 : 0.0;
    for (std::size_t i = 1; i < traj.points.size(); ++i) {
      bool relevant = false;
      const double m = margin_at(traj.points[i], relevant);
      if (relevant && m < floor - 1e-9) return false;
    }
  }
  return true;
}

}  // namespace lgl::agents
