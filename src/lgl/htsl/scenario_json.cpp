#include "lgl/htsl/scenario_json.hpp"

#include <iostream>
#include <iterator>
#include <set>
#include <sstream>

#include <fmt/format.h>

#include "lgl/util/error.hpp"
#include "lgl/util/files.hpp"
#include "lgl/util/json.hpp"

namespace lgl::htsl {

namespace {

using nlohmann::json;

[[noreturn]] void fail(const std::string& path, const std::string& message) {
  throw lgl::InputError(fmt::format("{}: {}", path, message));
}

const char* type_name(const json& j) { return j.type_name(); }

int get_int(const json& j, const std::string& path) {
  if (!j.is_number_integer()) fail(path, fmt::format("expected an integer, got {}", type_name(j)));
  // An unsigned number past INT64_MAX read as long long wraps (18446744073709551614 became -2).
  if (j.is_number_unsigned() && j.get<unsigned long long>() > static_cast<unsigned long long>(INT32_MAX))
    fail(path, "integer out of range");
  const auto v = j.get<long long>();
  if (v < INT32_MIN || v > INT32_MAX) fail(path, "integer out of range");
  return static_cast<int>(v);
}

const std::string& get_string(const json& j, const std::string& path) {
  if (!j.is_string()) fail(path, fmt::format("expected a string, got {}", type_name(j)));
  return j.get_ref<const std::string&>();
}

const json& member(const json& obj, const char* key, const std::string& path) {
  const auto it = obj.find(key);
  if (it == obj.end()) fail(path, fmt::format("missing field \"{}\"", key));
  return *it;
}

std::size_t car_of(const Scenario& sc, const json& j, const std::string& path) {
  const std::string& id = get_string(j, path);
  const auto idx = sc.car_index(id);
  if (!idx) fail(path, fmt::format("unknown car '{}'", id));
  return *idx;
}

}  // namespace

Scenario scenario_from_json(const json& j) {
  if (!j.is_object()) fail("(root)", fmt::format("expected an object, got {}", type_name(j)));
  lgl::check_json_keys(j, "", {"lanes", "cars", "states", "actions"});
  Scenario sc;
  sc.num_lanes = get_int(member(j, "lanes", "(root)"), "lanes");
  if (sc.num_lanes < 1 || sc.num_lanes > kMaxLanes)
    fail("lanes", fmt::format("must be in 1..{}, got {}", kMaxLanes, sc.num_lanes));

  const json& cars = member(j, "cars", "(root)");
  if (!cars.is_array() || cars.empty()) fail("cars", "expected a non-empty array of car ids");
  std::set<std::string> seen;
  for (std::size_t i = 0; i < cars.size(); ++i) {
    const std::string path = fmt::format("cars[{}]", i);
    const std::string& id = get_string(cars[i], path);
    if (id.empty()) fail(path, "empty car id");
    if (has_control_characters(id)) fail(path, fmt::format("car id {:?}: control characters are not allowed", id));
    if (!seen.insert(id).second) fail(path, fmt::format("duplicate car '{}'", id));
    sc.cars.push_back(id);
  }
  if (sc.cars.front() != kEgo) fail("cars[0]", fmt::format("must be \"ego\", got '{}'", sc.cars.front()));
  const std::size_t n = sc.cars.size();

  const json& states = member(j, "states", "(root)");
  if (!states.is_array() || states.empty()) fail("states", "expected a non-empty array of states");
  for (std::size_t t = 0; t < states.size(); ++t) {
    const std::string spath = fmt::format("states[{}]", t);
    const json& st = states[t];
    if (!st.is_object()) fail(spath, fmt::format("expected an object, got {}", type_name(st)));
    lgl::check_json_keys(st, spath, {"lanes", "dist"});
    LogicalState s;
    s.lane.assign(n, -1);
    s.dist.assign(n * n, 0);

    const std::string lpath = lgl::key_path(spath, "lanes");
    const json& lanes = member(st, "lanes", spath);
    if (!lanes.is_object()) fail(lpath, fmt::format("expected an object car -> lane, got {}", type_name(lanes)));
    for (const auto& [id, lane] : lanes.items()) {
      const std::string path = fmt::format("{}.{}", lpath, id);
      const auto idx = sc.car_index(id);
      if (!idx) fail(lpath, fmt::format("unknown car '{}'", id));
      const int l = get_int(lane, path);
      if (l < 0 || l >= sc.num_lanes) fail(path, fmt::format("lane {} outside 0..{}", l, sc.num_lanes - 1));
      s.lane[*idx] = l;
    }
    for (std::size_t i = 0; i < n; ++i)
      if (s.lane[i] < 0) fail(lpath, fmt::format("no lane for car '{}'", sc.cars[i]));

    const std::string dpath = lgl::key_path(spath, "dist");
    const json& dist = member(st, "dist", spath);
    if (!dist.is_array()) fail(dpath, fmt::format("expected an array of [car, car, class], got {}", type_name(dist)));
    std::vector<bool> given(n * n, false);
    for (std::size_t k = 0; k < dist.size(); ++k) {
      const std::string path = fmt::format("{}[{}]", dpath, k);
      const json& e = dist[k];
      if (!e.is_array() || e.size() != 3) fail(path, "expected [car, car, class]");
      const std::size_t a = car_of(sc, e[0], path);
      const std::size_t b = car_of(sc, e[1], path);
      if (a == b) fail(path, fmt::format("distance of car '{}' to itself", sc.cars[a]));
      const int d = get_int(e[2], path + "[2]");
      if (d < -2 || d > 2) fail(path + "[2]", fmt::format("distance class {} outside -2..2", d));
      if (given[a * n + b] && s.d(a, b) != d)
        fail(path, fmt::format("D({}, {}) = {} contradicts the earlier D({}, {}) = {}", sc.cars[a], sc.cars[b], d,
                               sc.cars[a], sc.cars[b], s.d(a, b)));
      s.set_d(a, b, d);
      given[a * n + b] = given[b * n + a] = true;
    }
    for (std::size_t a = 0; a < n; ++a)
      for (std::size_t b = a + 1; b < n; ++b)
        if (!given[a * n + b]) fail(dpath, fmt::format("no distance for the pair ('{}', '{}')", sc.cars[a], sc.cars[b]));
    sc.states.push_back(std::move(s));
  }

  const std::size_t steps = sc.states.size() - 1;
  const auto it = j.find("actions");
  if (it == j.end()) {
    if (steps > 0) fail("(root)", fmt::format("missing field \"actions\" ({} steps needed)", steps));
  } else {
    const json& actions = *it;
    if (!actions.is_array()) fail("actions", fmt::format("expected an array, got {}", type_name(actions)));
    if (actions.size() != steps)
      fail("actions", fmt::format("{} states need {} action steps, got {}", sc.states.size(), steps, actions.size()));
    for (std::size_t t = 0; t < steps; ++t) {
      const std::string apath = fmt::format("actions[{}]", t);
      const json& step = actions[t];
      if (!step.is_object()) fail(apath, fmt::format("expected an object car -> action, got {}", type_name(step)));
      std::vector<Action> a(n, Action::kKeep);
      for (const auto& [id, act] : step.items()) {
        const auto idx = sc.car_index(id);
        if (!idx) fail(apath, fmt::format("unknown car '{}'", id));
        const std::string path = fmt::format("{}.{}", apath, id);
        const std::optional<Action> parsed = parse_action(get_string(act, path));
        if (!parsed)
          fail(path, fmt::format("unknown action '{}' (expected keep, inc_dist, dec_dist, cut_left or cut_right)",
                                 act.get<std::string>()));
        a[*idx] = *parsed;
      }
      sc.actions.push_back(std::move(a));
    }
  }
  return sc;
}

json scenario_to_json(const Scenario& sc) {
  try {
    validate(sc);
  } catch (const std::invalid_argument& e) {
    throw lgl::InputError(e.what());
  }
  json j;
  j["lanes"] = sc.num_lanes;
  j["cars"] = sc.cars;
  json states = json::array();
  const std::size_t n = sc.cars.size();
  for (const LogicalState& s : sc.states) {
    json lanes = json::object();
    for (std::size_t i = 0; i < n; ++i) lanes[sc.cars[i]] = s.lane[i];
    json dist = json::array();
    for (std::size_t a = 0; a < n; ++a)
      for (std::size_t b = a + 1; b < n; ++b) dist.push_back(json::array({sc.cars[a], sc.cars[b], s.d(a, b)}));
    states.push_back(json{{"lanes", lanes}, {"dist", dist}});
  }
  j["states"] = states;
  json actions = json::array();
  for (const std::vector<Action>& step : sc.actions) {
    json a = json::object();
    for (std::size_t i = 0; i < n; ++i)
      if (step[i] != Action::kKeep) a[sc.cars[i]] = std::string(to_string(step[i]));
    actions.push_back(a);
  }
  j["actions"] = actions;
  return j;
}

Scenario read_scenario_file(const std::string& path) {
  const std::string source = lgl::input_name(path);
  const json j = lgl::parse_json(lgl::read_input(path), source);
  try {
    return scenario_from_json(j);
  } catch (const lgl::InputError& e) {
    throw lgl::InputError(fmt::format("{}: {}", source, e.what()));
  }
}

}  // namespace lgl::htsl
