// Pure building blocks of the highway simulator (HighwayEnv semantics): math helpers, the kinematic
// bicycle model, the lane-keeping controller, IDM, and the swept separating-axis collision test.
#pragma once

#include <array>
#include <cmath>

namespace lgl::sim {

inline constexpr double kPi = 3.14159265358979323846;

/// Python's ((x + pi) % (2 pi)) - pi with floored modulo (plain fmod is wrong for negatives).
double wrap_to_pi(double x);
/// HighwayEnv utils.not_zero: x if |x| > eps, else +eps (x >= 0) or -eps.
double not_zero(double x, double eps = 0.01);
/// Python float `a % b` (floored modulo, result has the sign of b).
double py_mod(double a, double b);
/// Python float `a // b` (CPython float_floor_div: (a - fmod(a, b)) / b, corrected for the sign and rounded
/// to the nearest integer), which is not floor(a / b): 15 // 0.1 = 149 while floor(15 / 0.1) = 150, since
/// 0.1 is slightly above 1/10. HighwayEnv's frames per policy step are int(f_sim // f_pol). b != 0.
double py_floordiv(double a, double b);
/// cos and sin of `angle` [rad], with an exact fast path for the common 0 (cos 0 = 1, sin 0 = 0 bit for bit).
inline void cos_sin(double angle, double& c, double& s) {
  if (angle == 0.0) {
    c = 1.0;
    s = 0.0;
  } else {
    c = std::cos(angle);
    s = std::sin(angle);
  }
}

/// Planar state integrated by the kinematic bicycle model.
struct Kinematics {
  double x = 0.0;        ///< [m]
  double y = 0.0;        ///< [m]
  double heading = 0.0;  ///< [rad]
  double speed = 0.0;    ///< [m/s]
};

/// HighwayEnv Vehicle.step without the action clipping, impact and lane update: explicit Euler,
/// slip angle beta = atan(tan(steering)/2), centre of gravity at mid-length.
/// acceleration [m/s^2], steering [rad], dt [s], length [m].
void bicycle_step(Kinematics& k, double acceleration, double steering, double dt, double length = 5.0);

/// HighwayEnv ControlledVehicle.steering_control towards the centre line y = lane_y of a straight lane
/// along +x, clipped to +-pi/3. Returns the steering angle [rad].
double lane_steering_control(double y, double heading, double speed, double lane_y, double length = 5.0);

/// HighwayEnv's IDM constants (IDMVehicle class attributes).
struct IdmParams {
  double comfort_acc_max = 3.0;     ///< a [m/s^2]
  double comfort_acc_min = -5.0;    ///< b (negative) [m/s^2]
  double distance_wanted = 10.0;    ///< s0, centre-to-centre (5 m + one car length) [m]
  double time_wanted = 1.5;         ///< T [s]
  double acc_max = 6.0;             ///< clip of the executed command [m/s^2]
  double politeness = 0.0;          ///< MOBIL p
  double lane_change_min_acc_gain = 0.2;        ///< [m/s^2]
  double lane_change_max_braking_imposed = 2.0; ///< [m/s^2]
  double lane_change_delay = 1.0;               ///< [s]
};

/// IDM desired gap d* = s0 + v T + v dv / (2 sqrt(a |b|)) [m]; v [m/s], dv = projected closing speed [m/s].
double idm_desired_gap(const IdmParams& p, double v, double dv);
/// HighwayEnv IDMVehicle.acceleration, as computed by a car with exponent `delta`, for a follower with
/// speed v [m/s] and target speed v0 [m/s] (already clipped to [0, limit]); if has_front, d is the
/// centre distance [m] and dv the projected closing speed [m/s]. Not clipped to +-acc_max.
double idm_acceleration(const IdmParams& p, double delta, double v, double v0, bool has_front, double d, double dv);

/// A rectangle's corners (5 points: first repeated) at pose (x, y, heading) with given length/width.
using Polygon = std::array<std::array<double, 2>, 5>;
Polygon vehicle_polygon(double x, double y, double heading, double length, double width);

/// Result of the swept separating-axis test.
struct CollisionTest {
  bool intersecting = false;    ///< overlap (or touching) now
  bool will_intersect = false;  ///< overlap after moving A by disp_a and B by disp_b
  double tx = 0.0;              ///< minimum translation pushing A away from B [m] (valid if will_intersect)
  double ty = 0.0;              ///< [m]
};
/// HighwayEnv utils.are_polygons_intersecting (touching counts as intersecting).
CollisionTest polygons_intersecting(const Polygon& a, const Polygon& b, double dax, double day, double dbx, double dby);

}  // namespace lgl::sim
