#include "lgl/planning/vehicle_model.hpp"

#include <algorithm>
#include <cmath>

namespace lgl::planning {

double curvature_from_steering(double steering, double length) {
  const double beta = std::atan(0.5 * std::tan(steering));
  return 2.0 * std::sin(beta) / length;
}

double steering_from_curvature(double curvature, double length) {
  const double sin_beta = std::clamp(0.5 * curvature * length, -0.999, 0.999);
  return std::atan(2.0 * std::tan(std::asin(sin_beta)));
}

CartesianState motion_state(const BicycleState& car, double length) {
  CartesianState c;
  c.x = car.x;
  c.y = car.y;
  c.heading = car.heading + std::atan(0.5 * std::tan(car.steering));
  c.speed = car.speed;
  c.acceleration = car.acceleration;
  c.curvature = curvature_from_steering(car.steering, length);
  return c;
}

}  // namespace lgl::planning
