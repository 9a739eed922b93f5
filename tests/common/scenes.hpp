// Scripted scenes for tests: a vehicle to place in a sim::InitialState, and a simulator started from some.
#pragma once

#include <utility>
#include <vector>

#include "lgl/sim/simulator.hpp"

namespace lgl::test {

/// A vehicle at x [m] on the centre of `lane` (HighwayEnv's 4 m lanes), at `speed` [m/s], keeping that speed
/// (IDM target speed) unless it is the ego.
inline sim::VehicleInit vehicle(int id, double x, int lane, double speed, bool is_ego = false) {
  sim::VehicleInit v;
  v.id = id;
  v.is_ego = is_ego;
  v.x = x;
  v.y = 4.0 * lane;
  v.lane = lane;
  v.speed = speed;
  if (!is_ego) v.target_speed = speed;
  return v;
}

/// A simulator on `lanes` lanes (IDM traffic, 15 Hz frames and decisions) started from `vehicles`, for
/// `seconds` [s].
inline sim::Simulator highway(double seconds, std::vector<sim::VehicleInit> vehicles, int lanes = 3) {
  sim::SimConfig config;
  config.lanes = lanes;
  config.duration = seconds;
  config.simulation_frequency = 15.0;
  config.policy_frequency = 15.0;
  config.traffic = sim::TrafficModel::Idm;
  sim::Simulator simulator(config);
  sim::InitialState init;
  init.lanes = lanes;
  init.vehicles = std::move(vehicles);
  simulator.reset(init);
  return simulator;
}

}  // namespace lgl::test
