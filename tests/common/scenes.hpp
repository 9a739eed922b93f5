// Scripted scenes for tests: a vehicle to place in a sim::InitialState.
#pragma once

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

}  // namespace lgl::test
