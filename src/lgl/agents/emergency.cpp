#include "lgl/agents/emergency.hpp"

#include <algorithm>

#include "lgl/agents/rss_check.hpp"
#include "lgl/sim/controllers.hpp"
#include "lgl/util/param_check.hpp"

namespace lgl::agents {

void validate(const EmergencyParams& p) {
  require_finite(p.target_speed, "emergency.target_speed");
  require_positive(p.steering_speed_floor, "emergency.steering_speed_floor");
  require_non_negative(p.queue_range, "emergency.queue_range");
  guidance::validate(p.standoff, "emergency.standoff");
}

double without_reversing(double acceleration, double speed, double period) {
  require_positive(period, "command period");  // 0 or NaN would turn the guard off silently
  return std::max(acceleration, -speed / period);
}

namespace {
// How stopped the leader counts for the standoff: its own share, or that of a car up to queue_range ahead of it on
// the ego's lane (as sim::lane_leader sees it), the queue it is about to join (density 2.0, seed 105: the ego
// followed a leader still at 5 m/s, stopped 11.5 m behind it when it stopped, and waited there for 48 s).
double leader_stopped_share(const sim::Observation& obs, const sim::VehicleState& leader, const EmergencyParams& p) {
  double share = p.standoff.share(leader.speed);
  for (const sim::VehicleState& o : obs.others)
    if (o.x > leader.x && o.x - leader.x <= p.queue_range && sim::on_ego_lane(obs, o.y))
      share = std::max(share, p.standoff.share(o.speed));
  return share;
}
}  // namespace

sim::EgoCommand emergency_command(const sim::Observation& obs, const EmergencyParams& p) {
  sim::IdmParams idm;
  if (const sim::VehicleState* leader = sim::lane_leader(obs)) {
    const double w = leader_stopped_share(obs, *leader, p);  // 1: stopped
    const double stopped_s0 = p.standoff.gap + 0.5 * (leader->length + obs.ego.length);  // centre to centre
    idm.distance_wanted = (1.0 - w) * idm.distance_wanted + w * stopped_s0;
  }
  sim::EgoCommand command = sim::idm_lane_keeping_command(obs, p.target_speed, idm);
  const sim::VehicleState& e = obs.ego;
  command.acceleration = without_reversing(command.acceleration, e.speed, obs.command_period);
  if (e.speed < p.steering_speed_floor)
    command.steering = sim::lane_steering_control(e.y, e.heading, p.steering_speed_floor, obs.road.lane_center_y(e.lane), e.length);
  return command;
}

double rss_capped_braking(const sim::Observation& obs, double acceleration, const htsl::RssParams& rss) {
  if (acceleration >= -rss.a_brake_min) return acceleration;
  const bool capped = rss_rear_margin(obs, rss) < 0.0 && rss_front_margin_after(obs, 0.0, 0.0, rss) >= 0.0;
  return capped ? -rss.a_brake_min : acceleration;
}

}  // namespace lgl::agents
