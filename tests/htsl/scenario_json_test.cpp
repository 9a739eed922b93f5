#include <gtest/gtest.h>

#include <functional>
#include <random>

#include "lgl/htsl/scenario_json.hpp"
#include "lgl/util/error.hpp"
#include "random_formula.hpp"

using namespace lgl::htsl;
using nlohmann::json;

namespace {

json example() {
  return json::parse(R"({
    "lanes": 3,
    "cars": ["ego", "c1", "c2"],
    "states": [
      {"lanes": {"ego": 1, "c1": 1, "c2": 2}, "dist": [["c1", "ego", 2], ["ego", "c2", -1], ["c1", "c2", 2]]},
      {"lanes": {"ego": 0, "c1": 1, "c2": 2}, "dist": [["c1", "ego", 2], ["c2", "ego", 1], ["c2", "c1", -2]]}
    ],
    "actions": [{"ego": "cut_left"}]
  })");
}

std::string error_of(const json& j) {
  try {
    scenario_from_json(j);
  } catch (const lgl::InputError& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace

TEST(ScenarioJson, ReadsTheDocumentedFormat) {
  const Scenario sc = scenario_from_json(example());
  EXPECT_NO_THROW(validate(sc));
  EXPECT_EQ(sc.num_lanes, 3);
  EXPECT_EQ(sc.cars, (std::vector<std::string>{"ego", "c1", "c2"}));
  ASSERT_EQ(sc.states.size(), 2u);
  EXPECT_EQ(sc.states[0].lane, (std::vector<int>{1, 1, 2}));
  EXPECT_EQ(sc.states[0].d(1, 0), 2);
  EXPECT_EQ(sc.states[0].d(0, 1), -2);  // implied orientation
  EXPECT_EQ(sc.states[0].d(0, 2), -1);
  EXPECT_EQ(sc.states[0].d(2, 0), 1);
  EXPECT_EQ(sc.states[1].d(1, 2), 2);   // given as ["c2", "c1", -2]
  ASSERT_EQ(sc.actions.size(), 1u);
  EXPECT_EQ(sc.actions[0], (std::vector<Action>{Action::kCutLeft, Action::kKeep, Action::kKeep}));  // missing = keep
}

TEST(ScenarioJson, SingleSnapshotNeedsNoActions) {
  json j = example();
  j["states"].erase(1);
  j.erase("actions");
  const Scenario sc = scenario_from_json(j);
  EXPECT_EQ(sc.length(), 0u);
}

TEST(ScenarioJson, RoundTripOnRandomScenarios) {
  std::mt19937 rng(3);
  for (int k = 0; k < 200; ++k) {
    const Scenario sc = test_util::random_scenario(rng, 1 + k % 4, {"ego", "a", "b", "c"}, k % 5);
    const json j = scenario_to_json(sc);
    const Scenario back = scenario_from_json(json::parse(j.dump()));
    ASSERT_EQ(back.num_lanes, sc.num_lanes);
    ASSERT_EQ(back.cars, sc.cars);
    ASSERT_EQ(back.states, sc.states);
    ASSERT_EQ(back.actions, sc.actions);
  }
}

TEST(ScenarioJson, ErrorsNameTheJsonPath) {
  struct Case {
    std::function<void(json&)> edit;
    const char* expected;
  };
  const std::vector<Case> cases = {
      {[](json& j) { j["states"][1]["dist"].push_back({"c9", "ego", 1}); }, "states[1].dist[3]: unknown car 'c9'"},
      {[](json& j) { j["states"][0]["dist"].push_back({"c2", "ego", 2}); }, "states[0].dist[3]: D(c2, ego) = 2 contradicts the earlier D(c2, ego) = 1"},
      {[](json& j) { j["states"][0]["dist"].push_back({"ego", "c1", 1}); }, "states[0].dist[3]: D(ego, c1) = 1"},
      {[](json& j) { j["states"][0]["dist"].erase(2); }, "states[0].dist: no distance for the pair ('c1', 'c2')"},
      {[](json& j) { j["states"][0]["dist"][0][2] = 3; }, "states[0].dist[0][2]: distance class 3 outside -2..2"},
      {[](json& j) { j["states"][0]["dist"][0] = {"c1", "c1", 0}; }, "states[0].dist[0]: distance of car 'c1' to itself"},
      {[](json& j) { j["states"][0]["dist"][0] = {"c1", 2}; }, "states[0].dist[0]: expected [car, car, class]"},
      {[](json& j) { j["states"][1]["lanes"].erase("c2"); }, "states[1].lanes: no lane for car 'c2'"},
      {[](json& j) { j["states"][1]["lanes"]["c2"] = 3; }, "states[1].lanes.c2: lane 3 outside 0..2"},
      {[](json& j) { j["states"][1]["lanes"]["c2"] = "x"; }, "states[1].lanes.c2: expected an integer, got string"},
      {[](json& j) { j["states"][0]["lanes"]["zz"] = 1; }, "states[0].lanes: unknown car 'zz'"},
      {[](json& j) { j["actions"][0]["ego"] = "jump"; }, "actions[0].ego: unknown action 'jump'"},
      {[](json& j) { j["actions"][0]["c7"] = "keep"; }, "actions[0]: unknown car 'c7'"},
      {[](json& j) { j["actions"].push_back(json::object()); }, "actions: 2 states need 1 action steps, got 2"},
      {[](json& j) { j.erase("actions"); }, "missing field \"actions\""},
      {[](json& j) { j["cars"] = {"c1", "ego", "c2"}; }, "cars[0]: must be \"ego\""},
      {[](json& j) { j["cars"] = {"ego", "c1", "c1"}; }, "cars[2]: duplicate car 'c1'"},
      {[](json& j) { j["lanes"] = 0; }, "lanes: must be in 1..16, got 0"},
      {[](json& j) { j["lanes"] = 1000000000; }, "lanes: must be in 1..16"},  // a formula over lanes would not end
      {[](json& j) { j["foo"] = 1; }, "foo: unknown key"},
      {[](json& j) { j["states"][0]["colour"] = "red"; }, "states[0].colour: unknown key"},
      {[](json& j) { j.erase("states"); }, "missing field \"states\""},
      {[](json& j) { j["states"] = json::array(); }, "states: expected a non-empty array"},
      // unsigned numbers past INT64_MAX wrapped: 18446744073709551614 was read as class -2
      {[](json& j) { j["states"][0]["dist"][0][2] = 18446744073709551614ull; }, "states[0].dist[0][2]: integer out of range"},
      {[](json& j) { j["lanes"] = 18446744073709551615ull; }, "lanes: integer out of range"},
      {[](json& j) { j["cars"][1] = "c\n1"; }, "cars[1]: car id \"c\\n1\": control characters are not allowed"},
  };
  for (const Case& c : cases) {
    json j = example();
    c.edit(j);
    const std::string e = error_of(j);
    EXPECT_NE(e.find(c.expected), std::string::npos) << "got: " << e << "\nexpected: " << c.expected;
  }
  EXPECT_NE(error_of(json::array()).find("expected an object"), std::string::npos);
}
