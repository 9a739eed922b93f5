// Road and vehicle-state helpers of the agent-facing observation.
#include "lgl/sim/observation.hpp"

#include <cmath>

namespace lgl::sim {

int Road::lane_at(double y) const {
  int best = 0;
  double best_d = std::abs(y);
  for (int i = 1; i < lanes; ++i) {
    const double d = std::abs(y - i * lane_width);
    if (d < best_d) {  // strict: a boundary tie stays with the lower index
      best_d = d;
      best = i;
    }
  }
  return best;
}

double VehicleState::vx() const { return speed * std::cos(heading); }
double VehicleState::vy() const { return speed * std::sin(heading); }

}  // namespace lgl::sim
