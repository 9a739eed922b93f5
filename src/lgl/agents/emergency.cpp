#include "lgl/agents/emergency.hpp"

#include <algorithm>

#include "lgl/sim/controllers.hpp"
#include "lgl/sim/dynamics.hpp"

namespace lgl::agents {

sim::EgoCommand emergency_command(const sim::Observation& obs, const EmergencyParams& p) {
  sim::EgoCommand command = sim::idm_lane_keeping_command(obs, p.target_speed);
  const sim::VehicleState& e = obs.ego;
  // Stop within the period at most (and come back to 0 if moving backwards), never reverse.
  command.acceleration = std::max(command.acceleration, -e.speed / p.period);
  if (e.speed < p.steering_speed_floor)
    command.steering = sim::lane_steering_control(e.y, e.heading, p.steering_speed_floor, obs.road.lane_center_y(e.lane), e.length);
  return command;
}

}  // namespace lgl::agents
