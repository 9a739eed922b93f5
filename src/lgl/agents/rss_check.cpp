#include "lgl/agents/rss_check.hpp"

#include <algorithm>

#include <cmath>
#include <limits>

namespace lgl::agents {

namespace {
// Does the lateral extent [y - w/2, y + w/2] overlap the band of the lane holding y_other?
bool shares_lane(const sim::Road& road, double y_ego, double ego_width, double y_other) {
  const double centre = road.lane_center_y(road.lane_at(y_other));
  return std::abs(y_ego - centre) < 0.5 * (road.lane_width + ego_width);
}
}  // namespace

bool keeps_rss_front(std::span<const planning::TrajectoryPoint> points, std::span<const planning::Obstacle> obstacles,
                     const sim::Road& road, const htsl::RssParams& rss, double ego_length, double ego_width,
                     double extra_gap, bool exempt_cut_ins, double recover_time) {
  if (points.size() < 2) return true;
  const planning::TrajectoryPoint& p0 = points.front();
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
    if (!exempt_cut_ins && relevant0 && m0 < 0.0) return false;
    const double m_start = exempt_cut_ins && relevant0 && m0 < 0.0 ? m0 : 0.0;
    for (std::size_t i = 1; i < points.size(); ++i) {
      bool relevant = false;
      const double m = margin_at(points[i], relevant);
      // A car inside the margin at t = 0 must see the margin restored linearly within recover_time
      // (holding it at its initial value let the tracking error eat the rest: R0 frames in the sim).
      const double floor = m_start + (0.0 - m_start) * std::min(1.0, (points[i].t - p0.t) / recover_time);
      if (relevant && m < floor - 1e-9) return false;
    }
  }
  return true;
}

double rss_front_margin_after(const sim::Observation& obs, double accel, double dt, const htsl::RssParams& rss) {
  const sim::VehicleState& e = obs.ego;
  const double evx = e.vx();
  const double v1 = std::max(0.0, evx + accel * dt);
  const double x1 = e.x + 0.5 * (evx + v1) * dt;
  const double y1 = e.y + e.vy() * dt;
  double best = std::numeric_limits<double>::infinity();
  for (const sim::VehicleState& o : obs.others) {
    const double vx = o.vx();
    const double xo = o.x + vx * dt, yo = o.y + o.vy() * dt;
    if (xo < x1 || !(shares_lane(obs.road, y1, e.width, yo) || shares_lane(obs.road, e.y, e.width, o.y))) continue;
    const double gap = xo - x1 - 0.5 * (o.length + e.length);
    best = std::min(best, gap - htsl::rss_distance(vx, v1, rss));
  }
  return best;
}

double rss_rear_margin(const sim::Observation& obs, const htsl::RssParams& rss) {
  const sim::VehicleState& e = obs.ego;
  double best = std::numeric_limits<double>::infinity();
  for (const sim::VehicleState& o : obs.others) {
    if (o.x >= e.x || !shares_lane(obs.road, e.y, e.width, o.y)) continue;
    const double gap = e.x - o.x - 0.5 * (o.length + e.length);
    best = std::min(best, gap - htsl::rss_distance(e.vx(), o.vx(), rss));
  }
  return best;
}

bool keeps_standoff(const planning::Trajectory& held, std::span<const planning::Obstacle> obstacles,
                    const sim::Observation& obs, const guidance::Standoff& standoff, double ego_length) {
  if (held.points.empty()) return true;
  const planning::TrajectoryPoint& end = held.points.back();
  if (end.speed <= standoff.stopped_speed) return true;
  const double half_lane = 0.5 * obs.road.lane_width;
  for (const planning::Obstacle& o : obstacles) {
    const double room = standoff.gap * standoff.share(o.speed);
    const double o_x_end = o.x + o.speed * std::cos(o.heading) * end.t;
    if (!(room > 0.0) || o_x_end <= end.x || std::abs(o.y - end.y) >= half_lane) continue;
    const double half = 0.5 * (o.length + ego_length);
    const bool on_ego_lane = std::abs(o.y - obs.ego.y) < half_lane && o.x > obs.ego.x;
    const double allowed = on_ego_lane ? std::min(o.x - obs.ego.x - half, room) : room;
    if (o_x_end - end.x - half < allowed) return false;
  }
  return true;
}

}  // namespace lgl::agents
