#include "lgl/agents/perception.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <string_view>

#include <fmt/format.h>

#include "lgl/util/error.hpp"

namespace lgl::agents {

namespace {
// Out of line: the formatting (and its allocation) happens only on the error path.
[[noreturn]] void refuse(const sim::VehicleState* vehicle, bool is_ego, const std::string& what) {
  if (!vehicle) throw InputError("observation: " + what);
  if (is_ego) throw InputError(fmt::format("observation: ego (car {}): {}", vehicle->id, what));
  throw InputError(fmt::format("observation: car {}: {}", vehicle->id, what));
}

[[noreturn]] void refuse_value(const sim::VehicleState* vehicle, bool is_ego, std::string_view field, double value) {
  refuse(vehicle, is_ego,
         std::isnan(value) ? fmt::format("{} is NaN", field) : fmt::format("{} is {}", field, value));
}

void check_finite(const sim::VehicleState* vehicle, bool is_ego, std::string_view field, double value) {
  if (!std::isfinite(value)) refuse_value(vehicle, is_ego, field, value);
}

void check_positive(const sim::VehicleState* vehicle, bool is_ego, std::string_view field, double value) {
  if (!std::isfinite(value)) refuse_value(vehicle, is_ego, field, value);
  if (!(value > 0.0)) refuse(vehicle, is_ego, fmt::format("{} must be positive, got {}", field, value));
}

void check_vehicle(const sim::VehicleState& v, bool is_ego, int lanes) {
  check_finite(&v, is_ego, "x", v.x);
  check_finite(&v, is_ego, "y", v.y);
  check_finite(&v, is_ego, "heading", v.heading);
  check_finite(&v, is_ego, "speed", v.speed);
  check_positive(&v, is_ego, "length", v.length);
  check_positive(&v, is_ego, "width", v.width);
  if (v.lane < 0 || v.lane >= lanes)
    refuse(&v, is_ego, fmt::format("lane {} is outside the road (lanes 0..{})", v.lane, lanes - 1));
}
}  // namespace

void check_observation(const sim::Observation& obs) {
  check_finite(nullptr, false, "time", obs.time);
  check_positive(nullptr, false, "command_period", obs.command_period);
  if (obs.road.lanes < 1) refuse(nullptr, false, fmt::format("road.lanes must be >= 1, got {}", obs.road.lanes));
  check_positive(nullptr, false, "road.lane_width", obs.road.lane_width);
  check_finite(nullptr, false, "ego_acceleration", obs.ego_acceleration);
  check_finite(nullptr, false, "ego_steering", obs.ego_steering);
  check_vehicle(obs.ego, true, obs.road.lanes);
  for (std::size_t i = 0; i < obs.others.size(); ++i) {
    const sim::VehicleState& v = obs.others[i];
    check_vehicle(v, false, obs.road.lanes);
    // Quadratic, but over some 50 ints and without allocating; the HTSL ids ("v<id>") must be unique.
    for (std::size_t j = 0; j < i; ++j)
      if (obs.others[j].id == v.id) refuse(&v, false, "id given to two cars");
  }
}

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
