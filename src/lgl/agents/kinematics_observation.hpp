// HighwayEnv's default "Kinematics" observation (highway-v0), as a pure function of vehicle states.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

namespace lgl::agents {

/// One vehicle as the observation sees it (highway frame: x along the road, y = 4 m x lane index).
struct KinematicsVehicle {
  double x = 0.0;        ///< longitudinal position [m]
  double y = 0.0;        ///< lateral position [m], lane i has its centre at y = 4 i
  double speed = 0.0;    ///< speed along the heading [m/s]
  double heading = 0.0;  ///< heading relative to the road [rad]
};

/// KinematicObservation defaults of HighwayEnv (features presence, x, y, vx, vy; absolute = False,
/// order = "sorted", normalize = True, clip = True, see_behind = False).
struct KinematicsParams {
  int vehicles_count = 5;               ///< rows, the ego included
  double perception_distance = 200.0;   ///< Euclidean cut-off, 5 x MAX_SPEED (40 m/s) [m], strict
  double behind_limit = -10.0;          ///< others need lane distance > this (-2 x car length) [m]
  double x_range = 200.0;               ///< x normalised over [-x_range, x_range] [m]
  double lane_width = 4.0;              ///< y normalised over +-lane_width x lanes_count [m]
  double v_range = 80.0;                ///< vx, vy normalised over [-v_range, v_range] [m/s]
  bool clip = true;                     ///< clip normalised features to [-1, 1]
};

/// Number of floats in one observation (vehicles_count x 5 features, row-major).
constexpr std::size_t kKinematicsFeatures = 5;
inline std::size_t kinematics_size(const KinematicsParams& p) {
  return static_cast<std::size_t>(p.vehicles_count) * kKinematicsFeatures;
}

/// Writes the observation into `out` (size kinematics_size(p)), row-major:
/// row 0 = ego with absolute values, rows 1.. = the nearest others (by |dx|, stable in `others`
/// order, which must be the road order), relative to the ego, then zero rows. `lanes_count` sets
/// the y range. Does not allocate when `others` has no more than 64 vehicles.
/// Throws lgl::InputError if `out` has the wrong size, lanes_count < 1 or a state is not finite.
void kinematics_observation(const KinematicsVehicle& ego, std::span<const KinematicsVehicle> others,
                            int lanes_count, const KinematicsParams& p, std::span<float> out);

/// Convenience overload returning a fresh vector.
std::vector<float> kinematics_observation(const KinematicsVehicle& ego,
                                          std::span<const KinematicsVehicle> others, int lanes_count,
                                          const KinematicsParams& p = {});

}  // namespace lgl::agents
