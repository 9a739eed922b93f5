// agents::check_observation and its use by every agent (review 27 F1): an ill-formed observation is an
// lgl::InputError naming the car and the field, never a silent NaN command or a car that is ignored.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "lgl/agents/episode.hpp"
#include "lgl/agents/perception.hpp"
#include "lgl/sim/simulator.hpp"
#include "lgl/util/error.hpp"
#include "../common/scenes.hpp"

using namespace lgl;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// Review 27's probe scene (3 lanes): the ego at 25 m/s on lane 1, a leader (car 1) 50 m ahead at 20 m/s, a car
// on each other lane (car 2 on lane 0 ahead, car 3 on lane 2 behind).
sim::Simulator probe_scene() {
  using lgl::test::vehicle;
  return lgl::test::highway(5.0, {vehicle(0, 100.0, 1, 25.0, true), vehicle(1, 150.0, 1, 20.0),
                                  vehicle(2, 130.0, 0, 25.0), vehicle(3, 80.0, 2, 25.0)});
}

sim::VehicleState& car(sim::Observation& obs, int id) {
  for (sim::VehicleState& v : obs.others)
    if (v.id == id) return v;
  throw std::logic_error("no car " + std::to_string(id));
}

struct Corruption {
  std::function<void(sim::Observation&)> apply;
  std::string message;
};

std::vector<Corruption> corruptions() {
  return {
      {[](sim::Observation& o) { car(o, 1).speed = kNaN; }, "observation: car 1: speed is NaN"},
      {[](sim::Observation& o) { car(o, 1).speed = kInf; }, "observation: car 1: speed is inf"},
      {[](sim::Observation& o) { car(o, 1).heading = kNaN; }, "observation: car 1: heading is NaN"},
      {[](sim::Observation& o) { car(o, 1).x = kNaN; }, "observation: car 1: x is NaN"},
      {[](sim::Observation& o) { car(o, 3).y = -kInf; }, "observation: car 3: y is -inf"},
      {[](sim::Observation& o) { car(o, 2).length = kNaN; }, "observation: car 2: length is NaN"},
      {[](sim::Observation& o) { car(o, 2).length = 0.0; }, "observation: car 2: length must be positive, got 0"},
      {[](sim::Observation& o) { car(o, 2).width = kInf; }, "observation: car 2: width is inf"},
      {[](sim::Observation& o) { car(o, 2).lane = 3; }, "observation: car 2: lane 3 is outside the road (lanes 0..2)"},
      {[](sim::Observation& o) { car(o, 3).lane = -1; }, "observation: car 3: lane -1 is outside the road (lanes 0..2)"},
      {[](sim::Observation& o) { car(o, 3).id = 1; }, "observation: car 1: id given to two cars"},
      {[](sim::Observation& o) { o.ego.speed = kNaN; }, "observation: ego (car 0): speed is NaN"},
      {[](sim::Observation& o) { o.ego.x = kInf; }, "observation: ego (car 0): x is inf"},
      {[](sim::Observation& o) { o.ego.heading = kNaN; }, "observation: ego (car 0): heading is NaN"},
      {[](sim::Observation& o) { o.ego.length = -1.0; }, "observation: ego (car 0): length must be positive, got -1"},
      {[](sim::Observation& o) { o.ego.lane = 7; }, "observation: ego (car 0): lane 7 is outside the road (lanes 0..2)"},
      {[](sim::Observation& o) { o.time = kNaN; }, "observation: time is NaN"},
      {[](sim::Observation& o) { o.command_period = 0.0; }, "observation: command_period must be positive, got 0"},
      {[](sim::Observation& o) { o.ego_acceleration = kNaN; }, "observation: ego_acceleration is NaN"},
      {[](sim::Observation& o) { o.ego_steering = kInf; }, "observation: ego_steering is inf"},
      {[](sim::Observation& o) { o.road.lane_width = kNaN; }, "observation: road.lane_width is NaN"},
  };
}

}  // namespace

TEST(CheckObservation, AWellFormedObservationPasses) {
  sim::Simulator simulator = probe_scene();
  sim::Observation obs;
  simulator.observe(obs);
  EXPECT_NO_THROW(agents::check_observation(obs));
}

// Each agent drives 10 normal cycles (the LGL agent is then executing an S1 and has a trajectory), then gets
// one corrupted observation: an InputError with the exact message, thrown before the cycle is counted, and the
// agent goes on with the next well-formed observation. Before: NaN commands from all three agents for a NaN
// speed or heading, and Lattice and IDM+MOBIL drove on as if a car with a NaN x were not there.
TEST(CheckObservation, EveryAgentRefusesAnIllFormedObservationNamingTheCarAndTheField) {
  for (const char* name : {"lgl", "lattice", "idm-mobil"}) {
    for (const Corruption& corruption : corruptions()) {
      SCOPED_TRACE(::testing::Message() << name << ": " << corruption.message);
      sim::Simulator simulator = probe_scene();
      const auto agent = agents::make_agent(name);
      agent->reset();
      sim::Observation obs;
      for (int i = 0; i < 10; ++i) {
        simulator.observe(obs);
        simulator.step(agent->act(obs));
      }
      simulator.observe(obs);
      sim::Observation bad = obs;
      corruption.apply(bad);
      const long cycles = agent->counters().cycles;
      try {
        (void)agent->act(bad);
        ADD_FAILURE() << "act() accepted the observation";
      } catch (const InputError& e) {
        EXPECT_EQ(std::string(e.what()), corruption.message);
      } catch (const std::exception& e) {
        ADD_FAILURE() << "not an InputError: " << e.what();
      }
      EXPECT_EQ(agent->counters().cycles, cycles) << "the cycle ran before the check";
      const sim::EgoCommand next = agent->act(obs);
      EXPECT_TRUE(std::isfinite(next.acceleration) && std::isfinite(next.steering));
    }
  }
}
