// Simple ego controllers that read only the Observation (CLI episodes, calibration runs, baselines).
#pragma once

#include "lgl/sim/observation.hpp"
#include "lgl/sim/simulator.hpp"

namespace lgl::sim {

/// The authors' `plan_without_model` fallback: HighwayEnv IDM (a = 3, b = -5, s0 = 10 m centre gap,
/// T = 1.5 s, delta = 4) towards target_speed [m/s] behind the nearest car ahead within 1 m of the ego's
/// lane, plus HighwayEnv's lane-keeping steering on the ego's current lane. Returns a continuous command.
EgoCommand idm_lane_keeping_command(const Observation& obs, double target_speed = 30.0);

}  // namespace lgl::sim
