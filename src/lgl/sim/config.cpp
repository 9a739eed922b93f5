// YAML config and JSON initial-state loading for the highway simulator.
#include "lgl/sim/config.hpp"

#include <cmath>
#include <functional>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>

#include "lgl/util/error.hpp"
#include "lgl/util/files.hpp"
#include "lgl/util/json.hpp"
#include "lgl/util/yaml.hpp"

namespace lgl::sim {

std::string to_string(TrafficModel m) { return m == TrafficModel::Idm ? "idm" : "nde"; }

TrafficModel traffic_model_from_string(const std::string& s, const std::string& where) {
  if (s == "idm") return TrafficModel::Idm;
  if (s == "nde") return TrafficModel::Nde;
  throw InputError(located(where, "expected \"idm\" or \"nde\", got \"" + s + "\""));
}

namespace {

using Setter = std::function<void(const YAML::Node&, const std::string&)>;

Setter num(double& d) {
  return [&d](const YAML::Node& n, const std::string& w) {
    d = yaml_scalar<double>(n, w, "a number");
    if (!std::isfinite(d)) throw InputError(w + ": expected a finite number");
  };
}
Setter integer(int& i) {
  return [&i](const YAML::Node& n, const std::string& w) { i = yaml_scalar<int>(n, w, "an integer"); };
}

void apply(const YAML::Node& node, const std::string& where, const std::map<std::string, Setter>& keys) {
  if (!node.IsMap()) throw InputError(located(where, "expected a mapping"));
  for (const auto& kv : node) {
    // parse_yaml already refuses such keys; this covers a node built another way (sim_config_from_yaml)
    if (!kv.first.IsScalar()) throw InputError(located(where, "a key must be a name"));
    const std::string key = kv.first.Scalar();
    const auto it = keys.find(key);
    if (it == keys.end()) throw InputError(located(where, "unknown key \"" + key + "\""));
    it->second(kv.second, key_path(where, key));
  }
}

}  // namespace

SimConfig sim_config_from_yaml(const YAML::Node& node, const std::string& where) {
  SimConfig c;
  if (!node || node.IsNull()) return c;
  NdeParams& p = c.nde;
  MetricsParams& mp = c.metrics;
  const std::map<std::string, Setter> nde_keys{
      {"v0_mean", num(p.v0_mean)}, {"v0_sd", num(p.v0_sd)}, {"v0_min", num(p.v0_min)}, {"v0_max", num(p.v0_max)},
      {"headway_median", num(p.headway_median)}, {"headway_sigma_ln", num(p.headway_sigma_ln)},
      {"headway_min", num(p.headway_min)}, {"jam_gap", num(p.jam_gap)}, {"acc_max", num(p.acc_max)},
      {"comfort_brake", num(p.comfort_brake)}, {"acc_limit", num(p.acc_limit)}, {"noise_sd", num(p.noise_sd)},
      {"noise_tau", num(p.noise_tau)}, {"lc_decision_period", num(p.lc_decision_period)},
      {"lc_politeness", num(p.lc_politeness)}, {"lc_min_gain", num(p.lc_min_gain)},
      {"lc_max_braking", num(p.lc_max_braking)}, {"lc_gain_scale", num(p.lc_gain_scale)},
      {"lc_prob_max", num(p.lc_prob_max)}, {"lc_leader_range", num(p.lc_leader_range)},
      {"lc_min_speed", num(p.lc_min_speed)}, {"spawn_cf_share", num(p.spawn_cf_share)},
      {"spawn_ff_gap_min", num(p.spawn_ff_gap_min)}, {"spawn_ff_gap_span", num(p.spawn_ff_gap_span)}};
  IdmParams& ip = c.idm;
  const std::map<std::string, Setter> idm_keys{
      {"comfort_acc_max", num(ip.comfort_acc_max)}, {"comfort_acc_min", num(ip.comfort_acc_min)},
      {"distance_wanted", num(ip.distance_wanted)}, {"time_wanted", num(ip.time_wanted)},
      {"acc_max", num(ip.acc_max)}, {"politeness", num(ip.politeness)},
      {"lane_change_min_acc_gain", num(ip.lane_change_min_acc_gain)},
      {"lane_change_max_braking_imposed", num(ip.lane_change_max_braking_imposed)},
      {"lane_change_delay", num(ip.lane_change_delay)}};
  const std::map<std::string, Setter> metric_keys{
      {"rss_rho", num(mp.rss_rho)}, {"rss_accel", num(mp.rss_accel)}, {"rss_brake_min", num(mp.rss_brake_min)},
      {"rss_brake_max", num(mp.rss_brake_max)}, {"sandwich_headway", num(mp.sandwich_headway)},
      {"sandwich_min_gap", num(mp.sandwich_min_gap)}};
  const std::map<std::string, Setter> keys{
      {"lanes", integer(c.lanes)},
      {"lane_width", num(c.lane_width)},
      {"speed_limit", num(c.speed_limit)},
      {"vehicles_count", integer(c.vehicles_count)},
      {"density", num(c.density)},
      {"duration", num(c.duration)},
      {"road_length", num(c.road_length)},
      {"simulation_frequency", num(c.simulation_frequency)},
      {"policy_frequency", num(c.policy_frequency)},
      {"traffic",
       [&c](const YAML::Node& n, const std::string& w) {
         c.traffic = traffic_model_from_string(yaml_scalar<std::string>(n, w, "a string"), w);
       }},
      {"seed", [&c](const YAML::Node& n, const std::string& w) { c.seed = yaml_scalar<std::uint64_t>(n, w, "a non-negative integer"); }},
      {"ego_initial_speed", num(c.ego_initial_speed)},
      {"ego_initial_lane", integer(c.ego_initial_lane)},
      {"ego_spacing", num(c.ego_spacing)},
      {"max_acceleration", num(c.max_acceleration)},
      {"max_steering", num(c.max_steering)},
      {"float32_action", [&c](const YAML::Node& n, const std::string& w) { c.float32_action = yaml_scalar<bool>(n, w, "true or false"); }},
      {"target_speeds",
       [&c](const YAML::Node& n, const std::string& w) {
         if (!n.IsSequence() || n.size() == 0) throw InputError(w + ": expected a non-empty list of numbers");
         c.target_speeds.clear();
         for (std::size_t i = 0; i < n.size(); ++i) {
           double d = 0;
           num(d)(n[i], w + "[" + std::to_string(i) + "]");
           c.target_speeds.push_back(d);
         }
       }},
      {"idm", [&idm_keys](const YAML::Node& n, const std::string& w) { apply(n, w, idm_keys); }},
      {"nde", [&nde_keys](const YAML::Node& n, const std::string& w) { apply(n, w, nde_keys); }},
      {"metrics", [&metric_keys](const YAML::Node& n, const std::string& w) { apply(n, w, metric_keys); }},
  };
  apply(node, where, keys);
  validate(c, where);  // ranges too, so that a bad file is reported by name before a Simulator is built
  return c;
}

namespace {

// A reader called with an empty `where` names its keys alone (key_path); the file comes first: "<file>: <key>".
template <class Read>
auto named_by_file(const std::string& path, Read read) {
  try {
    return read();
  } catch (const InputError& e) {
    throw InputError(path + ": " + e.what());
  }
}

}  // namespace

SimConfig load_sim_config(const std::string& path) {
  const YAML::Node node = parse_yaml(read_file(path), path);
  return named_by_file(path, [&] { return sim_config_from_yaml(node, ""); });
}

namespace {

double jnum(const nlohmann::json& o, const char* key, const std::string& where, bool required, double dflt) {
  const auto it = o.find(key);
  if (it == o.end() || it->is_null()) {
    if (required) throw InputError(key_path(where, key) + ": missing");
    return dflt;
  }
  if (!it->is_number()) throw InputError(key_path(where, key) + ": expected a number");
  const double d = it->get<double>();
  if (!std::isfinite(d)) throw InputError(key_path(where, key) + ": expected a finite number");
  return d;
}

int jint(const nlohmann::json& o, const char* key, const std::string& where, bool required, int dflt,
         bool string_ok = false) {
  const auto it = o.find(key);
  if (it == o.end() || it->is_null()) {
    if (required) throw InputError(key_path(where, key) + ": missing");
    return dflt;
  }
  if (it->is_number_integer()) {
    const auto v = it->get<std::int64_t>();
    if (v < -1000000000 || v > 1000000000) throw InputError(key_path(where, key) + ": integer out of range");
    return static_cast<int>(v);
  }
  if (string_ok && it->is_string()) {  // ids are strings in the golden files
    try {
      std::size_t pos = 0;
      const int v = std::stoi(it->get<std::string>(), &pos);
      if (pos == it->get<std::string>().size()) return v;
    } catch (const std::exception&) {
    }
  }
  throw InputError(key_path(where, key) + ": expected an integer");
}

}  // namespace

InitialState initial_state_from_json(const nlohmann::json& j, const std::string& where) {
  if (!j.is_object()) throw InputError(located(where, "expected a JSON object"));
  // simulation_frequency and ego_action are read by `lgl sim --init`
  check_json_keys(j, where, {"lanes", "vehicles", "simulation_frequency", "ego_action"});
  InitialState s;
  s.lanes = jint(j, "lanes", where, true, 4);
  if (j.contains("simulation_frequency")) s.simulation_frequency = jnum(j, "simulation_frequency", where, true, 0);
  if (j.contains("ego_action")) {
    const std::string w = key_path(where, "ego_action");
    const nlohmann::json& a = j["ego_action"];
    if (!a.is_object()) throw InputError(w + ": expected {\"acc\": number, \"steer\": number}");
    check_json_keys(a, w, {"acc", "steer"});
    s.ego_action = EgoCommand::continuous(jnum(a, "acc", w, true, 0), jnum(a, "steer", w, true, 0));
  }
  const auto it = j.find("vehicles");
  if (it == j.end() || !it->is_array()) throw InputError(key_path(where, "vehicles") + ": expected an array");
  for (std::size_t k = 0; k < it->size(); ++k) {
    const nlohmann::json& o = (*it)[k];
    const std::string w = key_path(where, "vehicles[" + std::to_string(k) + "]");
    if (!o.is_object()) throw InputError(w + ": expected an object");
    check_json_keys(o, w, {"id", "kind", "x", "y", "heading", "speed", "lane", "target_lane", "target_speed", "delta",
                           "timer", "length", "width"});
    VehicleInit v;
    v.id = jint(o, "id", w, true, 0, /*string_ok=*/true);
    const auto kind = o.find("kind");
    if (kind == o.end() || !kind->is_string()) throw InputError(w + ".kind: expected \"ego\" or \"idm\"");
    if (*kind == "ego") {
      v.is_ego = true;
    } else if (*kind != "idm") {
      throw InputError(w + ".kind: expected \"ego\" or \"idm\", got " + kind->dump());
    }
    v.x = jnum(o, "x", w, true, 0);
    v.y = jnum(o, "y", w, true, 0);
    v.heading = jnum(o, "heading", w, false, 0);
    v.speed = jnum(o, "speed", w, true, 0);
    v.lane = jint(o, "lane", w, false, -1);
    v.target_lane = jint(o, "target_lane", w, false, -1);
    v.target_speed = jnum(o, "target_speed", w, false, -1.0);
    v.delta = jnum(o, "delta", w, false, 4.0);
    v.timer = jnum(o, "timer", w, false, -1.0);
    v.length = jnum(o, "length", w, false, 5.0);
    v.width = jnum(o, "width", w, false, 2.0);
    s.vehicles.push_back(v);
  }
  validate(s, where);  // duplicate ids, the ego, ranges: named by file here, not later at reset
  return s;
}

InitialState load_initial_state(const std::string& path) {
  const nlohmann::json doc = parse_json(read_file(path), path);
  return named_by_file(path, [&] { return initial_state_from_json(doc, ""); });
}

}  // namespace lgl::sim
