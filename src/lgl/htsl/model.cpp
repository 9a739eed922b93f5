#include "lgl/htsl/model.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>
#include <string_view>
#include <vector>

#include <fmt/format.h>

#include "lgl/util/param_check.hpp"

namespace lgl::htsl {

void validate(const RssParams& p) {
  // Upper bounds far beyond any car (the defaults are 0.1 s and 5 m/s^2) keep eq. 7 away from values where
  // one term rounds the others away.
  require_in_range(p.rho, 0.0, 10.0, "rss.rho");
  require_in_range(p.a_accel, 0.0, 100.0, "rss.a_accel");
  require_positive_at_most(p.a_brake_min, 100.0, "rss.a_brake_min");
  require_positive_at_most(p.a_brake_max, 100.0, "rss.a_brake_max");
}

double rss_distance(double v_front, double v_rear, const RssParams& p) {
  const double v_after_response = v_rear + p.rho * p.a_accel;
  const double d = v_rear * p.rho + 0.5 * p.a_accel * p.rho * p.rho +
                   v_after_response * v_after_response / (2.0 * p.a_brake_min) -
                   v_front * v_front / (2.0 * p.a_brake_max);
  return std::max(0.0, d);
}

namespace {
// Positions within this of a class boundary count as on it [m]. Why: eq. 7 subtracts two nearly equal
// squares and loc12 two positions, so a car placed exactly at a boundary by the spec's own numbers fell
// either side by rounding (review 26: equal speeds of 20 m/s give rss 4.0499999999999972, not 4.05, and a
// car at 9.05 m got class 2). 1 nm is far above that rounding for |s| <= 1e6 m and far below any real gap.
constexpr double kBoundaryTolerance = 1e-9;

// D for loc12 >= 0 (c1 not behind c2).
int class_ahead(const Car& front, const Car& rear, const RssParams& p) {
  const double loc = front.s - rear.s;
  const double len = 0.5 * (front.length + rear.length);
  if (loc <= len + kBoundaryTolerance) return 0;
  if (loc <= len + rss_distance(front.v, rear.v, p) + kBoundaryTolerance) return 1;
  return 2;
}
}  // namespace

int distance_class(const Car& c1, const Car& c2, const RssParams& p) {
  if (c1.s - c2.s >= 0.0) return class_ahead(c1, c2, p);
  return -class_ahead(c2, c1, p);
}

bool has_control_characters(std::string_view id) {
  return std::any_of(id.begin(), id.end(), [](char ch) { return static_cast<unsigned char>(ch) < 0x20 || ch == 0x7f; });
}

namespace {
// A control character (a newline) in an id ended the legend's comment line of --print-program, so the
// printed program differed from the one solved.
void check_id_characters(const std::string& id) {
  if (has_control_characters(id))
    throw std::invalid_argument(fmt::format("car id {:?}: control characters are not allowed", id));
}

void validate_cars(const std::vector<Car>& cars, int num_lanes) {
  if (num_lanes < 1) throw std::invalid_argument(fmt::format("lanes must be >= 1, got {}", num_lanes));
  bool has_ego = false;
  for (const Car& c : cars) {
    if (c.id.empty()) throw std::invalid_argument("car with an empty id");
    check_id_characters(c.id);
    if (c.lane < 0 || c.lane >= num_lanes)
      throw std::invalid_argument(
          fmt::format("car '{}': lane {} outside 0..{}", c.id, c.lane, num_lanes - 1));
    if (!std::isfinite(c.s) || !std::isfinite(c.v) || !std::isfinite(c.length) || c.length <= 0.0)
      throw std::invalid_argument(fmt::format("car '{}': s, v must be finite and length positive", c.id));
    // eq. 7 assumes driving forward: a rear car reversing away at -20 m/s counted as within the RSS distance
    if (c.v < 0.0 || c.v > kMaxCarSpeed)
      throw std::invalid_argument(fmt::format("car '{}': v = {} m/s outside 0..{} m/s", c.id, c.v, kMaxCarSpeed));
    has_ego = has_ego || c.id == kEgo;
  }
  if (!has_ego) throw std::invalid_argument("no car with id 'ego'");
  // Duplicates by sorting views: select_cars runs on every observed car each cycle, and a set of strings
  // allocated for each of them.
  std::vector<std::string_view> ids(cars.size());
  std::transform(cars.begin(), cars.end(), ids.begin(), [](const Car& c) { return std::string_view(c.id); });
  std::sort(ids.begin(), ids.end());
  if (const auto dup = std::adjacent_find(ids.begin(), ids.end()); dup != ids.end())
    throw std::invalid_argument(fmt::format("duplicate car id '{}'", *dup));
}
}  // namespace

std::vector<Car> select_cars(const std::vector<Car>& cars, int num_lanes, const SelectionParams& params) {
  validate_cars(cars, num_lanes);
  const Car& ego = *std::find_if(cars.begin(), cars.end(), [](const Car& c) { return c.id == kEgo; });
  std::vector<Car> out{ego};
  for (int lane = 0; lane < num_lanes; ++lane) {
    const Car* ahead = nullptr;
    const Car* behind = nullptr;
    for (const Car& c : cars) {
      if (c.id == kEgo || c.lane != lane) continue;
      const double gap = std::abs(c.s - ego.s);
      if (c.s >= ego.s) {
        const bool in_range = lane == ego.lane || gap <= params.front_range;
        // Ties on distance go to the earlier car in the input, so the choice is deterministic.
        if (in_range && (!ahead || gap < std::abs(ahead->s - ego.s))) ahead = &c;
      } else if (gap <= params.rear_range && (!behind || gap < std::abs(behind->s - ego.s))) {
        behind = &c;
      }
    }
    if (ahead) out.push_back(*ahead);
    if (behind) out.push_back(*behind);
  }
  return out;
}

std::string_view to_string(Action a) {
  switch (a) {
    case Action::kKeep: return "keep";
    case Action::kIncDist: return "inc_dist";
    case Action::kDecDist: return "dec_dist";
    case Action::kCutLeft: return "cut_left";
    case Action::kCutRight: return "cut_right";
  }
  return "?";
}

std::optional<Action> parse_action(std::string_view name) {
  for (Action a : kAllActions)
    if (to_string(a) == name) return a;
  return std::nullopt;
}

std::optional<std::size_t> Scenario::car_index(std::string_view id) const {
  for (std::size_t i = 0; i < cars.size(); ++i)
    if (cars[i] == id) return i;
  return std::nullopt;
}

Scenario make_snapshot(const std::vector<Car>& selected, int num_lanes, const RssParams& params) {
  validate_cars(selected, num_lanes);
  if (selected.front().id != kEgo) throw std::invalid_argument("make_snapshot: ego must come first");
  const std::size_t n = selected.size();
  Scenario sc;
  sc.num_lanes = num_lanes;
  LogicalState s0;
  s0.lane.resize(n);
  s0.dist.assign(n * n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    sc.cars.push_back(selected[i].id);
    s0.lane[i] = selected[i].lane;
    for (std::size_t j = i + 1; j < n; ++j) s0.set_d(i, j, distance_class(selected[i], selected[j], params));
  }
  sc.states.push_back(std::move(s0));
  return sc;
}

void validate(const Scenario& sc) {
  if (sc.num_lanes < 1) throw std::invalid_argument("scenario: lanes must be >= 1");
  if (sc.cars.empty() || sc.cars.front() != kEgo) throw std::invalid_argument("scenario: cars[0] must be 'ego'");
  const std::size_t n = sc.cars.size();
  if (std::set<std::string>(sc.cars.begin(), sc.cars.end()).size() != n)
    throw std::invalid_argument("scenario: duplicate car id");
  for (const std::string& id : sc.cars) check_id_characters(id);
  if (sc.states.empty()) throw std::invalid_argument("scenario: no state");
  if (sc.actions.size() + 1 != sc.states.size())
    throw std::invalid_argument(fmt::format("scenario: {} states need {} action steps, got {}", sc.states.size(),
                                            sc.states.size() - 1, sc.actions.size()));
  for (std::size_t t = 0; t < sc.states.size(); ++t) {
    const LogicalState& s = sc.states[t];
    if (s.lane.size() != n || s.dist.size() != n * n)
      throw std::invalid_argument(fmt::format("scenario: state {} has the wrong number of cars", t));
    for (std::size_t i = 0; i < n; ++i) {
      if (s.lane[i] < 0 || s.lane[i] >= sc.num_lanes)
        throw std::invalid_argument(fmt::format("scenario: state {}: car '{}' lane {} out of range", t, sc.cars[i], s.lane[i]));
      if (s.d(i, i) != 0) throw std::invalid_argument(fmt::format("scenario: state {}: D({},{}) != 0", t, sc.cars[i], sc.cars[i]));
      for (std::size_t j = 0; j < n; ++j) {
        if (s.d(i, j) < -2 || s.d(i, j) > 2 || s.d(i, j) != -s.d(j, i))
          throw std::invalid_argument(fmt::format("scenario: state {}: D({},{}) = {} is not antisymmetric in -2..2", t,
                                                  sc.cars[i], sc.cars[j], s.d(i, j)));
      }
    }
  }
  for (std::size_t t = 0; t < sc.actions.size(); ++t)
    if (sc.actions[t].size() != n)
      throw std::invalid_argument(fmt::format("scenario: action step {} has {} entries, expected {}", t, sc.actions[t].size(), n));
}

}  // namespace lgl::htsl
