#include "lgl/reasoning/reason_json.hpp"

#include <cmath>
#include <set>
#include <stdexcept>

#include <fmt/format.h>

#include "lgl/htsl/parser.hpp"
#include "lgl/util/error.hpp"
#include "lgl/util/json.hpp"

namespace lgl::reasoning {
namespace {

using nlohmann::json;

constexpr std::size_t kMaxCars = 33;  // what select_cars can return for 16 lanes

const json& need_object(const json& j, const std::string& where) {
  if (!j.is_object()) throw InputError(fmt::format("{}: expected an object", where));
  return j;
}

constexpr double kMaxAbsS = 1e6;     // [m]
constexpr double kMaxSpeed = 100.0;  // [m/s]
constexpr double kMaxLength = 100.0; // [m]

double get_number(const json& j, const std::string& where) {
  if (!j.is_number()) throw InputError(fmt::format("{}: expected a number", where));
  const double v = j.get<double>();
  if (!std::isfinite(v)) throw InputError(fmt::format("{}: expected a finite number", where));
  return v;
}

int get_int(const json& j, const std::string& where, int lo, int hi) {
  if (j.is_number_float() && std::isfinite(j.get<double>()) && std::trunc(j.get<double>()) == j.get<double>() &&
      std::abs(j.get<double>()) >= 9223372036854775808.0)
    // nlohmann reads an integer beyond 64 bits as a double: name the range, not the type
    throw InputError(fmt::format("{}: expected an integer in {}..{}, got {}", where, lo, hi, j.dump()));
  if (!j.is_number_integer()) throw InputError(fmt::format("{}: expected an integer", where));
  bool ok = false;
  long long v = 0;
  if (j.is_number_unsigned()) {
    const auto u = j.get<std::uint64_t>();
    ok = u <= static_cast<std::uint64_t>(hi);
    v = ok ? static_cast<long long>(u) : 0;
  } else {
    v = j.get<std::int64_t>();
    ok = true;
  }
  if (!ok || v < lo || v > hi) throw InputError(fmt::format("{}: expected an integer in {}..{}", where, lo, hi));
  return static_cast<int>(v);
}

std::string get_string(const json& j, const std::string& where) {
  if (!j.is_string()) throw InputError(fmt::format("{}: expected a string", where));
  return j.get<std::string>();
}

htsl::Scenario snapshot_from_cars(const json& cars, int lanes, const htsl::RssParams& rss,
                                  const htsl::SelectionParams& sel) {
  if (!cars.is_array()) throw InputError("cars: expected an array");
  std::vector<htsl::Car> list;
  for (std::size_t i = 0; i < cars.size(); ++i) {
    const std::string w = fmt::format("cars[{}]", i);
    const json& c = need_object(cars[i], w);
    check_json_keys(c, w, {"id", "lane", "s", "v", "length"});
    htsl::Car car;
    if (!c.contains("id")) throw InputError(w + ".id: missing");
    car.id = get_string(c["id"], w + ".id");
    if (car.id.empty()) throw InputError(w + ".id: empty");
    if (!c.contains("lane")) throw InputError(w + ".lane: missing");
    car.lane = get_int(c["lane"], w + ".lane", 0, lanes - 1);
    if (!c.contains("s")) throw InputError(w + ".s: missing");
    // Plausible ranges (the simulator's speed bound is 100 m/s too): beyond them eq. 7's terms round each
    // other away (at 1e17 m/s a car 10 m ahead counted as beyond the RSS distance).
    car.s = get_number(c["s"], w + ".s");
    if (std::abs(car.s) > kMaxAbsS) throw InputError(fmt::format("{}.s: expected a position within +-{} m", w, kMaxAbsS));
    if (!c.contains("v")) throw InputError(w + ".v: missing");
    car.v = get_number(c["v"], w + ".v");
    if (car.v < 0) throw InputError(w + ".v: expected a speed >= 0 [m/s]");  // RSS distances assume driving forward
    if (car.v > kMaxSpeed) throw InputError(fmt::format("{}.v: expected a speed <= {} [m/s]", w, kMaxSpeed));
    if (c.contains("length")) {
      car.length = get_number(c["length"], w + ".length");
      if (car.length <= 0 || car.length > kMaxLength)
        throw InputError(fmt::format("{}.length: expected a length in (0, {}] [m]", w, kMaxLength));
    }
    list.push_back(car);
  }
  try {
    return htsl::make_snapshot(htsl::select_cars(list, lanes, sel), lanes, rss);
  } catch (const std::invalid_argument& e) {
    throw InputError(fmt::format("cars: {}", e.what()));
  }
}

htsl::Scenario snapshot_from_logical(const json& snap, int lanes) {
  need_object(snap, "snapshot");
  check_json_keys(snap, "snapshot", {"lanes", "dist"});
  if (!snap.contains("lanes")) throw InputError("snapshot.lanes: missing");
  const json& lj = need_object(snap["lanes"], "snapshot.lanes");
  htsl::Scenario sc;
  sc.num_lanes = lanes;
  if (!lj.contains(std::string(htsl::kEgo))) throw InputError("snapshot.lanes: no entry for 'ego'");
  sc.cars.emplace_back(htsl::kEgo);
  for (auto it = lj.begin(); it != lj.end(); ++it)
    if (it.key() != htsl::kEgo) {
      if (it.key().empty()) throw InputError("snapshot.lanes: empty car id");
      sc.cars.push_back(it.key());
    }
  const std::size_t n = sc.cars.size();
  if (n > kMaxCars) throw InputError(fmt::format("snapshot.lanes: at most {} cars, got {}", kMaxCars, n));
  htsl::LogicalState s;
  s.lane.resize(n);
  s.dist.assign(n * n, 0);
  for (std::size_t i = 0; i < n; ++i) s.lane[i] = get_int(lj[sc.cars[i]], "snapshot.lanes." + sc.cars[i], 0, lanes - 1);
  if (!snap.contains("dist")) throw InputError("snapshot.dist: missing");
  const json& dj = snap["dist"];
  if (!dj.is_array()) throw InputError("snapshot.dist: expected an array");
  std::set<std::pair<std::size_t, std::size_t>> seen;
  for (std::size_t k = 0; k < dj.size(); ++k) {
    const std::string w = fmt::format("snapshot.dist[{}]", k);
    const json& e = dj[k];
    if (!e.is_array() || e.size() != 3) throw InputError(w + ": expected [car1, car2, D]");
    const std::string a = get_string(e[0], w + "[0]");
    const std::string b = get_string(e[1], w + "[1]");
    const int d = get_int(e[2], w + "[2]", -2, 2);
    const auto ia = sc.car_index(a);
    const auto ib = sc.car_index(b);
    if (!ia) throw InputError(fmt::format("{}[0]: unknown car '{}'", w, a));
    if (!ib) throw InputError(fmt::format("{}[1]: unknown car '{}'", w, b));
    if (*ia == *ib) throw InputError(fmt::format("{}: a car's distance to itself", w));
    const auto key = std::minmax(*ia, *ib);
    if (seen.count(key)) {
      if (s.d(*ia, *ib) != d) throw InputError(fmt::format("{}: contradicts an earlier entry for ({}, {})", w, a, b));
      continue;
    }
    seen.insert(key);
    s.set_d(*ia, *ib, d);
  }
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j)
      if (!seen.count({i, j}))
        throw InputError(fmt::format("snapshot.dist: missing pair ({}, {})", sc.cars[i], sc.cars[j]));
  sc.states.push_back(std::move(s));
  return sc;
}

}  // namespace

ReasonInput reason_input_from_json(const json& doc) {
  need_object(doc, "input");
  check_json_keys(doc, "", {"lanes", "cars", "snapshot", "goal", "preferences", "horizon", "time_budget", "weights",
                       "rss", "selection", "prediction"});
  ReasonInput in;
  if (!doc.contains("lanes")) throw InputError("lanes: missing");
  const int lanes = get_int(doc["lanes"], "lanes", 1, htsl::kMaxLanes);
  // Both only turn cars into a snapshot: with a snapshot given they would be silently ignored.
  if (doc.contains("snapshot") && !doc.contains("cars"))
    for (const char* key : {"rss", "selection"})
      if (doc.contains(key))
        throw InputError(fmt::format("{}: only with 'cars' (a 'snapshot' gives its distance classes itself)", key));
  if (doc.contains("rss")) {
    const json& r = need_object(doc["rss"], "rss");
    check_json_keys(r, "rss", {"rho", "a_accel", "a_brake_min", "a_brake_max"});
    if (r.contains("rho")) in.rss.rho = get_number(r["rho"], "rss.rho");
    if (r.contains("a_accel")) in.rss.a_accel = get_number(r["a_accel"], "rss.a_accel");
    if (r.contains("a_brake_min")) in.rss.a_brake_min = get_number(r["a_brake_min"], "rss.a_brake_min");
    if (r.contains("a_brake_max")) in.rss.a_brake_max = get_number(r["a_brake_max"], "rss.a_brake_max");
    try {
      htsl::validate(in.rss);
    } catch (const std::invalid_argument& e) {
      throw InputError(e.what());
    }
  }
  htsl::SelectionParams sel;
  if (doc.contains("selection")) {
    const json& r = need_object(doc["selection"], "selection");
    check_json_keys(r, "selection", {"front_range", "rear_range"});
    if (r.contains("front_range")) sel.front_range = get_number(r["front_range"], "selection.front_range");
    if (r.contains("rear_range")) sel.rear_range = get_number(r["rear_range"], "selection.rear_range");
    if (sel.front_range < 0) throw InputError("selection.front_range: expected a distance >= 0 [m]");
    if (sel.rear_range < 0) throw InputError("selection.rear_range: expected a distance >= 0 [m]");
  }
  const bool has_cars = doc.contains("cars");
  const bool has_snap = doc.contains("snapshot");
  if (has_cars == has_snap) throw InputError("input: give exactly one of 'cars' and 'snapshot'");
  in.problem.snapshot = has_cars ? snapshot_from_cars(doc["cars"], lanes, in.rss, sel)
                                 : snapshot_from_logical(doc["snapshot"], lanes);
  if (doc.contains("goal")) in.problem.goal = htsl::parse_formula(get_string(doc["goal"], "goal"), "goal");
  if (doc.contains("preferences")) {
    const json& p = doc["preferences"];
    if (!p.is_array()) throw InputError("preferences: expected an array of \"u : formula\" strings");
    for (std::size_t k = 0; k < p.size(); ++k) {
      const std::string w = fmt::format("preferences[{}]", k);
      auto prefs = htsl::parse_preferences(get_string(p[k], w), w);
      if (prefs.size() != 1) throw InputError(fmt::format("{}: expected one \"u : formula\", got {}", w, prefs.size()));
      in.problem.preferences.push_back(std::move(prefs[0]));
    }
  }
  if (doc.contains("horizon")) in.params.horizon = get_int(doc["horizon"], "horizon", 1, kMaxHorizon);
  if (doc.contains("time_budget")) {
    in.params.time_budget = get_number(doc["time_budget"], "time_budget");
  }
  if (doc.contains("weights")) {
    const json& w = need_object(doc["weights"], "weights");
    check_json_keys(w, "weights", {"w1", "w2", "w3"});
    if (w.contains("w1")) in.params.w1 = get_number(w["w1"], "weights.w1");
    if (w.contains("w2")) in.params.w2 = get_number(w["w2"], "weights.w2");
    if (w.contains("w3")) in.params.w3 = get_number(w["w3"], "weights.w3");
  }
  if (doc.contains("prediction")) {
    const json& p = need_object(doc["prediction"], "prediction");
    for (auto it = p.begin(); it != p.end(); ++it) {
      const std::string w = "prediction." + it.key();
      if (!in.problem.snapshot.car_index(it.key()))
        throw InputError(fmt::format("{}: unknown or unselected car '{}'", w, it.key()));
      if (it.key() == htsl::kEgo) throw InputError(w + ": the ego's actions are chosen, not predicted");
      if (!it.value().is_array()) throw InputError(w + ": expected an array of actions");
      std::vector<htsl::Action> acts;
      const htsl::Scenario& sc = in.problem.snapshot;
      int lane = sc.states.at(0).lane[*sc.car_index(it.key())];
      for (std::size_t k = 0; k < it.value().size(); ++k) {
        const std::string wk = fmt::format("{}[{}]", w, k);
        const auto a = htsl::parse_action(get_string(it.value()[k], wk));
        if (!a) throw InputError(wk + ": expected one of keep, inc_dist, dec_dist, cut_left, cut_right");
        // A predicted cut off the road is bad data here; the reasoner itself treats it as the spec says (no
        // scenario takes that step), which answered a typo with a silent "unsat".
        lane += *a == htsl::Action::kCutLeft ? -1 : *a == htsl::Action::kCutRight ? 1 : 0;
        if (lane < 0 || lane >= sc.num_lanes)
          throw InputError(fmt::format("{}: {} leaves the road (lanes 0..{})", wk, htsl::to_string(*a), sc.num_lanes - 1));
        acts.push_back(*a);
      }
      in.problem.predictions[it.key()] = std::move(acts);
    }
  }
  validate(in.problem);
  return in;
}

namespace {
json ego_view(const htsl::Scenario& sc, const htsl::LogicalState& s) {
  json dist = json::object();
  for (std::size_t i = 1; i < sc.cars.size(); ++i) dist[sc.cars[i]] = s.d(i, 0);
  return json{{"lane", s.lane.at(0)}, {"dist", dist}};
}
}  // namespace

json result_to_json(const ReasoningResult& r) {
  json out;
  out["status"] = to_string(r.status);
  out["goal_free"] = r.goal_free;
  json cands = json::array();
  for (const Candidate& c : r.candidates) {
    json jc;
    jc["action"] = std::string(htsl::to_string(c.action));
    jc["next"] = ego_view(c.witness, c.next);
    jc["length"] = c.length;
    jc["u_effi"] = c.u_effi;
    jc["u_pref"] = c.u_pref;
    jc["utility"] = c.utility;
    json w = json::array();
    for (std::size_t t = 0; t < c.witness.states.size(); ++t) {
      json step = ego_view(c.witness, c.witness.states[t]);
      step["action"] = t < c.witness.actions.size() ? json(std::string(htsl::to_string(c.witness.actions[t][0]))) : json();
      w.push_back(step);
    }
    jc["witness"] = w;
    cands.push_back(jc);
  }
  out["candidates"] = cands;
  out["selected"] = r.selected >= 0 ? json(r.selected) : json();
  out["stats"] = {{"ground_ms", r.stats.ground_ms}, {"solve_ms", r.stats.solve_ms}, {"one_step_ms", r.stats.one_step_ms},
                  {"goal_solve_ms", r.stats.goal_solve_ms}, {"last_model_ms", r.stats.last_model_ms}, {"models", r.stats.models},
                  {"solves", r.stats.solves}, {"conflicts", r.stats.conflicts}, {"choices", r.stats.choices},
                  {"early_stop", r.stats.early_stop},
                  {"lengths_ruled_out", r.stats.lengths_ruled_out}, {"cache_hit", r.stats.cache_hit}};
  return out;
}

}  // namespace lgl::reasoning
