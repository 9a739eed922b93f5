// Planner input/output value types: predicted obstacles and time-sampled trajectories.
#pragma once

#include <vector>

namespace lgl::planning {

/// Another car, as observed now; the planner predicts it at constant speed along its heading.
struct Obstacle {
  double x = 0.0;        ///< centre x [m]
  double y = 0.0;        ///< centre y [m]
  double heading = 0.0;  ///< heading [rad]
  double speed = 0.0;    ///< speed [m/s]
  double length = 5.0;   ///< full length [m]
  double width = 2.0;    ///< full width [m]
};

/// One sample of a planned trajectory.
struct TrajectoryPoint {
  double t = 0.0;             ///< time since the trajectory's start (plan time) [s]
  double x = 0.0;             ///< world x [m]
  double y = 0.0;             ///< world y [m]
  double heading = 0.0;       ///< direction of motion [rad]
  double speed = 0.0;         ///< speed [m/s]
  double acceleration = 0.0;  ///< tangential acceleration [m/s^2]
  double curvature = 0.0;     ///< path curvature [1/m]
  double s = 0.0;             ///< Frenet s [m]
  double l = 0.0;             ///< Frenet l [m]
};

/// The end state a trajectory was generated for (what the sampling region proposed).
struct EndState {
  double t = 0.0;          ///< duration of the manoeuvre T [s]
  double l = 0.0;          ///< target Frenet l [m]
  double v = 0.0;          ///< target speed ds/dt at T [m/s]
  bool has_s = false;      ///< true if the longitudinal end position is fixed (quintic s(t))
  double s = 0.0;          ///< target Frenet s at T [m], meaningful only if has_s
};

/// A time-sampled trajectory, points at t = 0, dt, 2 dt, ... (t = 0 is the plan-time state).
struct Trajectory {
  double t0 = 0.0;                      ///< absolute time of the first point [s]
  std::vector<TrajectoryPoint> points;  ///< samples in time order
  EndState end;                         ///< the end state it was generated for
  double cost = 0.0;                    ///< total cost (see LatticeCostWeights)
};

/// The trajectory's state at plan time `t` [s]: linear between the two samples around it (heading along the
/// shorter turn), the first or last sample outside them. `t` of the result is `t`. Needs at least one point.
TrajectoryPoint state_at(const Trajectory& trajectory, double t);

}  // namespace lgl::planning
