#include "lgl/agents/emergency.hpp"

#include "lgl/sim/controllers.hpp"

namespace lgl::agents {

sim::EgoCommand emergency_command(const sim::Observation& obs, const EmergencyParams& p) {
  return sim::idm_lane_keeping_command(obs, p.target_speed);
}

}  // namespace lgl::agents
