#include "lgl/agents/emergency.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "lgl/sim/controllers.hpp"
#include "lgl/sim/dynamics.hpp"

namespace lgl::agents {

void validate(const EmergencyParams& p) {
  if (!std::isfinite(p.target_speed)) throw std::invalid_argument("emergency.target_speed: must be finite");
  if (!(p.period > 0.0) || !std::isfinite(p.period)) throw std::invalid_argument("emergency.period: must be > 0 [s]");
  if (!(p.steering_speed_floor > 0.0) || !std::isfinite(p.steering_speed_floor))
    throw std::invalid_argument("emergency.steering_speed_floor: must be > 0 [m/s]");
}

double without_reversing(double acceleration, double speed, double period) {
  return std::max(acceleration, -speed / period);
}

sim::EgoCommand emergency_command(const sim::Observation& obs, const EmergencyParams& p) {
  sim::EgoCommand command = sim::idm_lane_keeping_command(obs, p.target_speed);
  const sim::VehicleState& e = obs.ego;
  command.acceleration = without_reversing(command.acceleration, e.speed, p.period);
  if (e.speed < p.steering_speed_floor)
    command.steering = sim::lane_steering_control(e.y, e.heading, p.steering_speed_floor, obs.road.lane_center_y(e.lane), e.length);
  return command;
}

}  // namespace lgl::agents
