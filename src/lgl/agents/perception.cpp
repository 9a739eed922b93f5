#include "lgl/agents/perception.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace lgl::agents {

std::string car_id(const sim::VehicleState& vehicle, bool is_ego) {
  if (is_ego) return std::string(htsl::kEgo);
  std::string id = std::to_string(vehicle.id);
  id.insert(id.begin(), 'v');  // (operator+ on a literal trips GCC 12's -Wrestrict false positive)
  return id;
}

namespace {
htsl::Car to_car(const sim::VehicleState& v, bool is_ego) {
  // A car creeping backwards (IDM at a standstill, as in HighwayEnv) counts as stopped: the RSS distance
  // (eq. 7) is for driving forward, and select_cars refuses v < 0.
  return htsl::Car{car_id(v, is_ego), v.lane, v.x, std::max(0.0, v.speed * std::cos(v.heading)), v.length};
}
}  // namespace

void to_htsl_cars(const sim::Observation& obs, std::vector<htsl::Car>& out) {
  out.clear();
  out.push_back(to_car(obs.ego, true));
  for (const sim::VehicleState& v : obs.others) out.push_back(to_car(v, false));
}

void to_obstacles(const sim::Observation& obs, double front_range, double rear_range,
                  std::vector<planning::Obstacle>& out) {
  out.clear();
  for (const sim::VehicleState& v : obs.others) {
    const double dx = v.x - obs.ego.x;
    if (dx > front_range || dx < -rear_range) continue;
    out.push_back(planning::Obstacle{v.x, v.y, v.heading, v.speed, v.length, v.width});
  }
}

planning::BicycleState ego_bicycle(const sim::Observation& obs) {
  return planning::BicycleState{obs.ego.x,     obs.ego.y, obs.ego.heading, obs.ego.speed, obs.ego_acceleration,
                                obs.ego_steering};
}

std::optional<std::size_t> leader_in_lane(const sim::Observation& obs, int lane) {
  std::optional<std::size_t> best;
  for (std::size_t i = 0; i < obs.others.size(); ++i) {
    const sim::VehicleState& v = obs.others[i];
    if (v.lane != lane || v.x < obs.ego.x) continue;
    if (!best || v.x < obs.others[*best].x) best = i;
  }
  return best;
}

std::optional<std::size_t> follower_in_lane(const sim::Observation& obs, int lane) {
  std::optional<std::size_t> best;
  for (std::size_t i = 0; i < obs.others.size(); ++i) {
    const sim::VehicleState& v = obs.others[i];
    if (v.lane != lane || v.x >= obs.ego.x) continue;
    if (!best || v.x > obs.others[*best].x) best = i;
  }
  return best;
}

}  // namespace lgl::agents
