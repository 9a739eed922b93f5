// The emergency policy every agent falls back to: IDM following of the current lane's leader, no lane change.
#pragma once

#include "lgl/sim/observation.hpp"
#include "lgl/sim/simulator.hpp"

namespace lgl::agents {

/// The authors' fallback (`plan_without_model`, prototype §1.2), as implemented by the simulator layer
/// (sim::idm_lane_keeping_command): HighwayEnv IDM (a = 3, b = -5, s0 = 10 m centre gap, T = 1.5 s,
/// delta = 4) behind the leader in the ego's lane, HighwayEnv lane keeping on the current lane.
struct EmergencyParams {
  double target_speed = 30.0;  ///< IDM desired speed [m/s]
};

/// The emergency command for this observation.
sim::EgoCommand emergency_command(const sim::Observation& observation, const EmergencyParams& params = {});

}  // namespace lgl::agents
