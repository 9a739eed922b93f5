// Pure-pursuit path tracking plus a speed/position controller for HighwayEnv's kinematic bicycle.
#pragma once

#include "lgl/planning/trajectory.hpp"
#include "lgl/planning/vehicle_model.hpp"

namespace lgl::planning {

/// Controller parameters (SI units). Gains were tuned on the tests in tests/planning/ (docs/planning.md).
struct PurePursuitParams {
  double length = 5.0;              ///< car length L of the bicycle model [m] (HighwayEnv LENGTH)
  double lookahead_min = 6.0;       ///< lookahead distance floor [m]
  double lookahead_time = 0.5;      ///< lookahead grows as lookahead_time * speed [s]
  double k_speed = 2.0;             ///< acceleration per m/s of speed error [1/s]
  double k_position = 1.0;          ///< acceleration per m of along-track position error [1/s^2]
                                    ///< (with k_speed: critically damped, zeta = 1, omega = 1 rad/s)
  double accel_min = -10.0;         ///< command range [m/s^2] (authors' acceleration_range)
  double accel_max = 10.0;          ///< command range [m/s^2]
  double steering_max = 0.7853981633974483;  ///< |steering| limit [rad] (HighwayEnv pi/4)
};

/// A control command for HighwayEnv's ContinuousAction (before normalisation to [-1, 1]).
struct ControlCommand {
  double acceleration = 0.0;  ///< [m/s^2], within [accel_min, accel_max]
  double steering = 0.0;      ///< front-wheel angle delta [rad], within +-steering_max
  double target_x = 0.0;      ///< lookahead point chosen (diagnostic) [m]
  double target_y = 0.0;      ///< lookahead point chosen (diagnostic) [m]
};

/// Steering and acceleration to follow `trajectory` at absolute time `t` (trajectory time is
/// t - trajectory.t0). Lateral: exact pure pursuit for the centre of HighwayEnv's bicycle (the circle
/// the centre drives at constant delta, tangent to heading + beta, through the lookahead point).
/// Longitudinal: reference acceleration + k_speed * speed error + k_position * along-track error at
/// time t. An empty trajectory gives a braking command (accel_min) with zero steering.
[[nodiscard]] ControlCommand pure_pursuit(const BicycleState& car, const Trajectory& trajectory,
                                          double t, const PurePursuitParams& params = {});

/// Slip angle beta giving the circle from the centre, tangent to body heading + beta, through a
/// point at distance d and bearing gamma from the body heading: tan(beta) = sin(gamma) / (d/L + cos(gamma)).
[[nodiscard]] double pursuit_slip_angle(double gamma, double distance, double length);

}  // namespace lgl::planning
