// `lgl reason` end to end: example scenes, --print-program, and bad input (exit 2 naming the field).
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "lgl/util/command.hpp"

namespace {

struct CliRun {
  int code = -1;
  std::string out;
};

CliRun run(const std::string& args) {
  const lgl::CommandResult c = lgl::run_command(std::string(LGL_CLI) + " " + args + " 2>&1");
  return {c.status, c.out};
}

std::string scene(const std::string& name) { return std::string(LGL_DATA_DIR) + "/scenes/" + name; }

std::string write_temp(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + name;
  std::ofstream(path) << text;
  return path;
}

TEST(ReasonCli, BlockedLaneSceneReachesGoalWithLaneChange) {
  const CliRun r = run("reason " + scene("blocked_lane.json") + " --time-budget 0");
  ASSERT_EQ(r.code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["status"], "goal");
  ASSERT_FALSE(j["candidates"].empty());
  ASSERT_TRUE(j["selected"].is_number_integer());
  for (const auto& c : j["candidates"]) {
    const auto& w = c["witness"];
    ASSERT_EQ(w.size(), c["length"].get<std::size_t>() + 1);  // no preferences: the witness is a shortest one
    EXPECT_EQ(w[0]["lane"], 1);                                 // S0: the ego on lane 1
    EXPECT_EQ(w[1]["lane"], c["next"]["lane"]);
    EXPECT_EQ(w[0]["action"], c["action"]);
    EXPECT_TRUE(w.back()["action"].is_null());
    for (auto& [car, d] : w.back()["dist"].items()) EXPECT_LE(d.get<int>(), 0) << car;  // overtaken all
    bool cut = false;
    for (const auto& s : w) cut = cut || s["action"] == "cut_left" || s["action"] == "cut_right";
    EXPECT_TRUE(cut);  // the car ahead on the ego's lane cannot be passed in-lane
  }
}

TEST(ReasonCli, ExampleScenesRun) {
  EXPECT_EQ(nlohmann::json::parse(run("reason " + scene("snapshot_fallback.json") + " --time-budget 0").out)["status"], "fallback");
  const CliRun p = run("reason " + scene("preferences.json") + " --time-budget 0");
  ASSERT_EQ(p.code, 0) << p.out;
  EXPECT_EQ(nlohmann::json::parse(p.out)["status"], "goal");
  // The answer's stats have the documented keys (docs/reasoning.md; review 34, N4: lengths_ruled_out was added
  // untested). With preferences in the fixed order (the default) the one-step solve comes first.
  const auto stats = nlohmann::json::parse(p.out)["stats"];
  std::vector<std::string> keys;
  for (const auto& [key, value] : stats.items()) keys.push_back(key);
  std::sort(keys.begin(), keys.end());
  EXPECT_EQ(keys, (std::vector<std::string>{"cache_hit", "choices", "conflicts", "early_stop", "goal_solve_ms", "ground_ms",
                                            "last_model_ms", "lengths_ruled_out", "models", "one_step_ms", "solve_ms",
                                            "solves"}));
  EXPECT_EQ(stats["solves"], 2);
  EXPECT_GT(stats["one_step_ms"].get<double>(), 0.0);
  EXPECT_GE(stats["lengths_ruled_out"].get<int>(), 0);
  const CliRun q = run("reason " + scene("prediction.json") + " --time-budget 0");
  ASSERT_EQ(q.code, 0) << q.out;
  EXPECT_EQ(nlohmann::json::parse(q.out)["status"], "goal");
}

TEST(ReasonCli, PrintProgram) {
  const CliRun r = run("reason " + scene("blocked_lane.json") + " --print-program");
  ASSERT_EQ(r.code, 0) << r.out;
  for (const char* part : {"#program base.", "#program state(t).", "#program step(t).", "#program check.",
                           "#external on0(C,L)", "1 { end(T)", "d0(0,1,"})
    EXPECT_NE(r.out.find(part), std::string::npos) << part;
}

TEST(ReasonCli, BadInputNamesTheField) {
  const std::string base = R"({"lanes": 3, "cars": [{"id": "ego", "lane": 1, "s": 0, "v": 20},
      {"id": "a", "lane": 1, "s": 30, "v": 20}, {"id": "b", "lane": 0, "s": 10, "v": BAD}]})";
  auto with = [&](const std::string& bad) {
    std::string t = base;
    t.replace(t.find("BAD"), 3, bad);
    return t;
  };
  struct Case {
    std::string text, expect;
  };
  const std::vector<Case> cases = {
      {with("\"fast\""), "cars[2].v: expected a number"},
      {with("20, \"colour\": 1"), "cars[2].colour: unknown key"},
      {R"({"lanes": 3, "cars": [{"id": "ego", "lane": 7, "s": 0, "v": 20}]})", "cars[0].lane"},
      {R"({"lanes": 2, "snapshot": {"lanes": {"ego": 0, "x": 1}, "dist": []}})", "missing pair"},
      {R"({"lanes": 2, "snapshot": {"lanes": {"ego": 0}, "dist": []}, "goal": "F on(ego,"})", "goal"},
      {R"({"lanes": 2, "snapshot": {"lanes": {"ego": 0}, "dist": []}, "prediction": {"zz": ["keep"]}})", "prediction.zz"},
      {R"({"lanes": 2, "snapshot": {"lanes": {"ego": 0}, "dist": []}, "horizons": 3})", "horizons: unknown key"},
      {"{not json", "bad JSON"},
      {R"({"lanes": 2, "cars": [{"id": "ego", "lane": 0, "s": 0, "v": 1e999, "length": 5}]})", "bad_8.json: bad JSON at cars[0].v: "},  // names where (review 32)
      // a repeated key would silently replace the first (nlohmann keeps the last)
      {R"({"lanes": 2, "snapshot": {"lanes": {"ego": 0}, "dist": []}, "horizon": 3, "horizon": 30})", "bad_9.json: horizon: duplicate key"},
      // numbers that overflow inside: a budget past the clock's range, utilities past double or int
      {R"({"lanes": 2, "snapshot": {"lanes": {"ego": 0}, "dist": []}, "time_budget": 1e12})", "time_budget: must be at most 3600 s"},
      {R"({"lanes": 2, "cars": [{"id": "ego", "lane": 0, "s": 0, "v": -25}]})", "cars[0].v: expected a speed >= 0"},
      {R"({"lanes": 2, "cars": [{"id": "ego", "lane": 0, "s": 0, "v": 25}], "selection": {"rear_range": -10}})",
       "selection.rear_range"},
      {R"({"lanes": 2, "snapshot": {"lanes": {"ego": 0}, "dist": []}, "weights": {"w1": 1e308}})", "weights.w1"},
      {R"({"lanes": 2, "snapshot": {"lanes": {"ego": 0}, "dist": []}, "weights": {"w3": -5}})", "weights.w3: must be >= 0"},
      {R"({"lanes": 2, "snapshot": {"lanes": {"ego": 0}, "dist": []}, "preferences": ["2147483647 : true"]})",
       "utility 2147483647 outside -1000000..1000000"},
      // absurd states: at 1e17 m/s eq. 7's v * rho term rounded away and a car 10 m ahead counted as beyond RSS
      {R"({"lanes": 2, "cars": [{"id": "ego", "lane": 0, "s": 0, "v": 1e17}, {"id": "a", "lane": 0, "s": 10, "v": 1e17}]})",
       "cars[0].v: expected a speed <= 100 [m/s]"},
      {R"({"lanes": 2, "cars": [{"id": "ego", "lane": 0, "s": 1e308, "v": 20}]})", "cars[0].s: expected a position within"},
      {R"({"lanes": 2, "cars": [{"id": "ego", "lane": 0, "s": 0, "v": 20, "length": 1e300}]})", "cars[0].length"},
      {R"({"lanes": 2, "cars": [{"id": "ego", "lane": 0, "s": 0, "v": 20}], "rss": {"rho": 1e300}})", "rss.rho: must be in [0, 10]"},
      // a predicted cut off the road: a silent "unsat" before
      {R"({"lanes": 2, "cars": [{"id": "ego", "lane": 1, "s": 0, "v": 20}, {"id": "a", "lane": 1, "s": 20, "v": 20}],
          "prediction": {"a": ["keep", "cut_left", "cut_left"]}})", "prediction.a[2]: cut_left leaves the road (lanes 0..1)"},
      // an integer past 64 bits is read as a double: the message names the range, not "expected an integer"
      {R"({"lanes": 99999999999999999999999, "snapshot": {"lanes": {"ego": 0}, "dist": []}})",
       "lanes: expected an integer in 1..16, got 9.999999999999999e+22"},
  };
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const std::string path = write_temp("bad_" + std::to_string(i) + ".json", cases[i].text);
    const CliRun r = run("reason " + path);
    EXPECT_EQ(r.code, 2) << cases[i].text << "\n" << r.out;
    EXPECT_NE(r.out.find(cases[i].expect), std::string::npos) << r.out;
  }
  EXPECT_EQ(run("reason /nonexistent/file.json").code, 2);
  const CliRun deep = run("reason " + scene("blocked_lane.json") + " --horizon 100000");  // was a 60 s+ hang
  EXPECT_EQ(deep.code, 2);
  EXPECT_NE(deep.out.find("horizon: must be in 1..64"), std::string::npos) << deep.out;
  EXPECT_EQ(run("reason " + scene("blocked_lane.json") + " --time-budget inf").code, 2);
  const CliRun dir = run("reason " + ::testing::TempDir());  // a directory is not an input file
  EXPECT_EQ(dir.code, 2);
  EXPECT_NE(dir.out.find("is a directory"), std::string::npos) << dir.out;
  // standard input is named "<stdin>" (as by `lgl formula check`); a directory there is a read error, not an
  // empty input
  const std::string torn = write_temp("torn.json", R"({"lanes": 3, "cars": [)");
  const CliRun from_stdin = run("reason - < " + torn);
  EXPECT_EQ(from_stdin.code, 2);
  EXPECT_NE(from_stdin.out.find("lgl: error: <stdin>: bad JSON"), std::string::npos) << from_stdin.out;
  const CliRun stdin_dir = run("reason - < /");
  EXPECT_EQ(stdin_dir.code, 2);
  EXPECT_NE(stdin_dir.out.find("<stdin>: cannot read: Is a directory"), std::string::npos) << stdin_dir.out;
}

TEST(ReasonCli, AFailedWriteOfTheAnswerIsAnError) {
  // stdout on a full disk: exit 1 with a message, not a silent success
  const lgl::CommandResult full =
      lgl::run_command(std::string(LGL_CLI) + " reason " + scene("blocked_lane.json") + " 2>&1 >/dev/full");
  EXPECT_EQ(full.status, 1);
  EXPECT_NE(full.out.find("cannot write to standard output"), std::string::npos) << full.out;
  // the same for --help, which CLI11 prints itself
  const lgl::CommandResult help = lgl::run_command(std::string(LGL_CLI) + " reason --help 2>&1 >/dev/full");
  EXPECT_EQ(help.status, 1);
  EXPECT_NE(help.out.find("cannot write to standard output"), std::string::npos) << help.out;
  EXPECT_EQ(lgl::run_command(std::string(LGL_CLI) + " reason --help").status, 0);
}

}  // namespace

namespace {
// A budget that runs out: the answer is still written whole (status "timeout", best so far), but the exit
// status is 3 and standard error says so, so that a script does not take it for the full answer.
TEST(ReasonCli, ATimeOutWritesTheAnswerAndExitsWithThree) {
  const std::string err = ::testing::TempDir() + "reason_timeout_err.txt";
  const lgl::CommandResult r =
      lgl::run_command(std::string(LGL_CLI) + " reason " + scene("blocked_lane.json") + " --time-budget 1e-9 2>" + err);
  EXPECT_EQ(r.status, 3) << r.out;
  const auto j = nlohmann::json::parse(r.out);  // stdout holds only the complete JSON answer
  EXPECT_EQ(j["status"], "timeout");
  std::ifstream in(err);
  const std::string message((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(message.find("time budget of 1e-09 s ran out"), std::string::npos) << message;
  EXPECT_NE(message.find("blocked_lane.json"), std::string::npos) << message;
  EXPECT_EQ(run("reason " + scene("blocked_lane.json") + " --time-budget 0 > /dev/null").code, 0);
}
}  // namespace
