// HighwayEnv's kinematic bicycle geometry: steering <-> path curvature, and the motion state of a car.
#pragma once

#include "lgl/planning/frenet.hpp"

namespace lgl::planning {

/// A car as HighwayEnv's `Vehicle` integrates it (highway_env.md §4): slip angle
/// beta = atan(tan(delta) / 2), position moves along heading + beta, heading rate v sin(beta) / (L/2).
struct BicycleState {
  double x = 0.0;             ///< centre x [m]
  double y = 0.0;             ///< centre y [m]
  double heading = 0.0;       ///< body heading psi [rad]
  double speed = 0.0;         ///< speed v [m/s]
  double acceleration = 0.0;  ///< last applied acceleration command [m/s^2]
  double steering = 0.0;      ///< last applied steering angle delta [rad]
};

/// Path curvature of the centre of a car with steering delta: kappa = 2 sin(beta) / L.
[[nodiscard]] double curvature_from_steering(double steering, double length);

/// Inverse of curvature_from_steering: delta = atan(2 tan(asin(kappa L / 2))); |kappa L / 2| is
/// clamped to 0.999 (beyond that no steering angle gives the curvature).
[[nodiscard]] double steering_from_curvature(double curvature, double length);

/// The centre's point-mass state: heading = psi + beta (direction of motion), curvature from delta.
[[nodiscard]] CartesianState motion_state(const BicycleState& car, double length);

}  // namespace lgl::planning
