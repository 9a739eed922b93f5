// Loading the simulator's inputs: SimConfig from YAML and exact initial states from JSON.
#pragma once

#include <string>

#include <nlohmann/json_fwd.hpp>
#include <yaml-cpp/yaml.h>

#include "lgl/sim/simulator.hpp"

namespace lgl::sim {

/// Parse a SimConfig from a YAML mapping whose keys mirror the struct (nested `nde:` and `metrics:`).
/// Missing keys keep their defaults; an unknown key or a wrong type throws lgl::InputError naming
/// `where` and the key (e.g. "sim.yaml: nde.v0_sd: expected a number").
SimConfig sim_config_from_yaml(const YAML::Node& node, const std::string& where = "sim config");
/// Load a SimConfig from a YAML file (InputError if unreadable or invalid).
SimConfig load_sim_config(const std::string& path);

/// Parse an initial state ({"lanes", "vehicles": [{id, kind, x, y, heading, speed, lane, ...}]}).
InitialState initial_state_from_json(const nlohmann::json& j, const std::string& where = "state");
/// Load an initial state from a JSON file (InputError if unreadable or invalid).
InitialState load_initial_state(const std::string& path);

/// Name of a traffic model ("idm" / "nde") and back (InputError naming `where` on an unknown name).
std::string to_string(TrafficModel m);
TrafficModel traffic_model_from_string(const std::string& s, const std::string& where);

}  // namespace lgl::sim
