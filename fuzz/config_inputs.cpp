// libFuzzer target: the simulator's input files. An input starting with '{' is an initial state (lgl::parse_json and
// sim::initial_state_from_json, `lgl sim --state`), any other a simulator config (lgl::parse_yaml and
// sim::sim_config_from_yaml, `--config`). Only lgl::InputError may escape; a config that passes is validated, and
// a small config or state drives a Simulator for one reset and one step, which must not fail either.
#include <cstddef>
#include <cstdint>
#include <string>

#include "lgl/sim/config.hpp"
#include "lgl/sim/simulator.hpp"
#include "lgl/util/error.hpp"
#include "lgl/util/json.hpp"
#include "lgl/util/yaml.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > 8192) return 0;
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    if (!text.empty() && text[0] == '{') {
      const lgl::sim::InitialState state = lgl::sim::initial_state_from_json(lgl::parse_json(text, "state"), "state");
      if (state.vehicles.size() > 60 || state.lanes > 8) return 0;
      lgl::sim::SimConfig config;
      config.lanes = state.lanes;
      lgl::sim::Simulator sim(config);
      sim.reset(state);
      sim.step(lgl::sim::EgoCommand::continuous(0.0, 0.0));
      return 0;
    }
    const lgl::sim::SimConfig config = lgl::sim::sim_config_from_yaml(lgl::parse_yaml(text, "config"), "config");
    lgl::sim::validate(config, "config");
    // Keep the run small: what a fuzzer can reach in a few ms.
    if (config.vehicles_count > 60 || config.lanes > 8 || config.simulation_frequency > 60.0 ||
        config.simulation_frequency / config.policy_frequency > 60.0)
      return 0;
    lgl::sim::Simulator sim(config);
    sim.reset();
    sim.step(lgl::sim::EgoCommand::continuous(0.0, 0.0));
  } catch (const lgl::InputError&) {
  }
  return 0;
}
