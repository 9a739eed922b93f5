// Simple ego controllers that read only the Observation (CLI episodes, calibration runs, baselines).
#pragma once

#include "lgl/sim/dynamics.hpp"
#include "lgl/sim/observation.hpp"
#include "lgl/sim/simulator.hpp"

namespace lgl::sim {

/// Whether a car whose centre is at `y` [m] counts as on the ego's lane for lane_leader: within lane_width / 2 + 1 m
/// of that lane's centre.
bool on_ego_lane(const Observation& obs, double y);

/// The car ahead of the ego (x >= the ego's) with the smallest x among those on_ego_lane, nullptr if none: the
/// leader the IDM below follows.
const VehicleState* lane_leader(const Observation& obs);

/// The authors' `plan_without_model` fallback: HighwayEnv IDM (`idm`, default a = 3, b = -5, s0 = 10 m
/// centre gap, T = 1.5 s; delta = 4) towards target_speed [m/s] behind lane_leader(obs), plus
/// HighwayEnv's lane-keeping steering on the ego's current lane. Returns a continuous command.
EgoCommand idm_lane_keeping_command(const Observation& obs, double target_speed = 30.0, const IdmParams& idm = {});

}  // namespace lgl::sim
