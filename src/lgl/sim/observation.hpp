// What an agent may see of the highway simulator: a plain snapshot of the road and every vehicle.
#pragma once

#include <cstdint>
#include <vector>

namespace lgl::sim {

/// Geometry of the straight multi-lane road. Lane 0 is the leftmost lane with its centre at y = 0;
/// +x is the direction of travel and +y points to the right (towards higher lane indices).
struct Road {
  int lanes = 4;               ///< number of lanes
  double lane_width = 4.0;     ///< lane width [m]
  double speed_limit = 30.0;   ///< speed limit of every lane [m/s]
  double length = 10000.0;     ///< length of every lane [m]

  /// Centre line of lane `lane` [m].
  [[nodiscard]] double lane_center_y(int lane) const { return lane * lane_width; }
  /// Closest lane to lateral position y [m]; a tie on a boundary goes to the lower index (HighwayEnv).
  [[nodiscard]] int lane_at(double y) const;
};

/// Pose and speed of one vehicle (the ego or another car).
struct VehicleState {
  int id = 0;                 ///< stable vehicle id within the episode; the ego is id 0
  double x = 0.0;             ///< centre position along the road [m]
  double y = 0.0;             ///< centre lateral position, +y to the right [m]
  double heading = 0.0;       ///< yaw angle, 0 = along +x, positive turns towards +y [rad] (not wrapped)
  double speed = 0.0;         ///< signed speed along the heading [m/s]
  int lane = 0;               ///< closest lane index (0 = leftmost)
  double length = 5.0;        ///< body length [m]
  double width = 2.0;         ///< body width [m]
  bool crashed = false;       ///< has collided in this episode (sticky)

  /// Velocity components (no slip angle, as HighwayEnv's `velocity`) [m/s].
  [[nodiscard]] double vx() const;
  [[nodiscard]] double vy() const;
};

/// Snapshot given to agents each policy step. Agents read only this, never simulator internals.
struct Observation {
  double time = 0.0;                 ///< simulated time since reset, frame / simulation_frequency [s] (not HighwayEnv's env.time)
  int frame = 0;                     ///< simulation frames since reset
  Road road;                         ///< road geometry
  VehicleState ego;                  ///< the controlled vehicle
  int ego_target_lane = 0;           ///< lane the ego's meta-action controller steers to (= ego.lane for continuous control)
  double ego_target_speed = 0.0;     ///< speed the meta-action controller tracks [m/s] (= ego.speed initially)
  double ego_acceleration = 0.0;     ///< last applied ego acceleration command [m/s^2]
  double ego_steering = 0.0;         ///< last applied ego front-wheel steering angle [rad]
  double command_period = 1.0 / 15.0;  ///< how long the next ego command is held: one policy step [s], > 0
  std::vector<VehicleState> others;  ///< every other vehicle, in simulator order (increasing spawn index)
};

}  // namespace lgl::sim
