// Simple observation-based ego controllers.
#include "lgl/sim/controllers.hpp"

#include <cmath>

#include "lgl/sim/dynamics.hpp"

namespace lgl::sim {

bool on_ego_lane(const Observation& obs, double y) {
  return std::abs(y - obs.road.lane_center_y(obs.ego.lane)) <= obs.road.lane_width / 2.0 + 1.0;
}

const VehicleState* lane_leader(const Observation& obs) {
  const VehicleState& e = obs.ego;
  const VehicleState* front = nullptr;
  for (const VehicleState& u : obs.others) {
    if (!on_ego_lane(obs, u.y)) continue;
    if (u.x >= e.x && (front == nullptr || u.x <= front->x)) front = &u;
  }
  return front;
}

EgoCommand idm_lane_keeping_command(const Observation& obs, double target_speed, const IdmParams& p) {
  const VehicleState& e = obs.ego;
  const double lane_y = obs.road.lane_center_y(e.lane);
  const VehicleState* front = lane_leader(obs);
  double acc = 0.0;
  if (front != nullptr) {
    const double c = std::cos(e.heading), s = std::sin(e.heading);
    const double dv = (e.vx() - front->vx()) * c + (e.vy() - front->vy()) * s;
    acc = idm_acceleration(p, 4.0, e.speed, target_speed, true, front->x - e.x, dv);
  } else {
    acc = idm_acceleration(p, 4.0, e.speed, target_speed, false, 0.0, 0.0);
  }
  const double steering = lane_steering_control(e.y, e.heading, e.speed, lane_y, e.length);
  return EgoCommand::continuous(acc, steering);
}

}  // namespace lgl::sim
