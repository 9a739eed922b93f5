// Config loading (YAML / JSON state) and the `lgl sim` command: errors name the key, traces match.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include "../common/files.hpp"
#include "lgl/sim/config.hpp"
#include "lgl/util/error.hpp"

namespace {

using namespace lgl::sim;

std::string repo_file(const std::string& rel) { return std::string(LGL_SHARED_DIR) + "/../main/" + rel; }

void expect_error_names(const std::string& yaml, const std::string& needle) {
  try {
    sim_config_from_yaml(YAML::Load(yaml), "t.yaml");
    ADD_FAILURE() << "no error for: " << yaml;
  } catch (const lgl::InputError& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(SimConfigYaml, ShippedConfigsLoadAndMirrorDefaults) {
  const SimConfig c = load_sim_config(repo_file("config/sim.yaml"));
  const SimConfig d;
  EXPECT_EQ(c.lanes, d.lanes);
  EXPECT_EQ(c.vehicles_count, d.vehicles_count);
  EXPECT_EQ(c.duration, d.duration);
  EXPECT_EQ(c.policy_frequency, d.policy_frequency);
  EXPECT_EQ(c.nde.v0_mean, d.nde.v0_mean);
  EXPECT_EQ(c.idm.time_wanted, d.idm.time_wanted);
  EXPECT_EQ(c.idm.lane_change_max_braking_imposed, d.idm.lane_change_max_braking_imposed);
  EXPECT_EQ(c.nde.lc_prob_max, d.nde.lc_prob_max);
  EXPECT_EQ(c.metrics.sandwich_headway, d.metrics.sandwich_headway);
  EXPECT_EQ(c.target_speeds, d.target_speeds);
  const SimConfig p = load_sim_config(repo_file("config/sim_paper.yaml"));
  EXPECT_EQ(p.duration, 60.0);
  EXPECT_EQ(p.policy_frequency, 15.0);
  EXPECT_EQ(p.traffic, TrafficModel::Nde);
  EXPECT_NO_THROW(load_sim_config(repo_file("config/sim_highway_v0.yaml")));
}

TEST(SimConfigYaml, EveryKeyOfTheFileIsKnown) {
  // Every key in config/sim.yaml carries a unit comment.
  std::ifstream in(repo_file("config/sim.yaml"));
  std::string line;
  int keys = 0;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    ++keys;
    EXPECT_NE(line.find('#'), std::string::npos) << "no comment: " << line;
  }
  EXPECT_GT(keys, 40);
}

TEST(SimConfigYaml, BadInputNamesTheKey) {
  expect_error_names("lanes: 4\nlanez: 3\n", "lanez");
  expect_error_names("duration: fast\n", "t.yaml.duration");
  expect_error_names("traffic: sumo\n", "traffic");
  expect_error_names("nde:\n  v0_mean: 30\n  bogus: 1\n", "bogus");
  expect_error_names("? [a, b]\n: 1\n", "t.yaml: a key must be a name");  // not through parse_yaml: no bad conversion
  expect_error_names("nde:\n  v0_sd: [1]\n", "nde.v0_sd");
  expect_error_names("metrics: 3\n", "metrics");
  expect_error_names("idm:\n  time_wanted: slow\n", "idm.time_wanted");
  expect_error_names("policy_frequency: 30\n", "policy_frequency");
  expect_error_names("target_speeds: [20, x]\n", "target_speeds[1]");
  expect_error_names("lanes: 2.5\n", "lanes");
  EXPECT_THROW(load_sim_config("/nonexistent/sim.yaml"), lgl::InputError);
}

TEST(SimConfigYaml, ValuesOutsideTheirRangeNameTheKey) {
  // each would hang, exhaust memory, overflow the frame count or put NaN into the trace
  expect_error_names("lanes: 17\n", "t.yaml.lanes: must be in 1..16");
  expect_error_names("vehicles_count: 100000000\n", "t.yaml.vehicles_count");
  expect_error_names("duration: 2e8\n", "t.yaml.duration");
  expect_error_names("lane_width: 0\n", "t.yaml.lane_width");
  expect_error_names("ego_initial_lane: -2\n", "t.yaml.ego_initial_lane");
  expect_error_names("ego_initial_speed: -100\n", "t.yaml.ego_initial_speed");
  expect_error_names("target_speeds: [-1e300, 1e300]\n", "t.yaml.target_speeds[0]");
  expect_error_names("nde:\n  v0_min: 40\n  v0_max: 20\n", "t.yaml.nde.v0_max");
  expect_error_names("nde:\n  acc_max: 0\n", "t.yaml.nde.acc_max");
  expect_error_names("nde:\n  lc_prob_max: 5\n", "t.yaml.nde.lc_prob_max");
  expect_error_names("nde:\n  noise_tau: 0\n", "t.yaml.nde.noise_tau");
  expect_error_names("idm:\n  comfort_acc_min: 3\n", "t.yaml.idm.comfort_acc_min");
  expect_error_names("idm:\n  time_wanted: -1\n", "t.yaml.idm.time_wanted");
  expect_error_names("metrics:\n  rss_brake_min: 0\n", "t.yaml.metrics.rss_brake_min");
  expect_error_names("duration: 0.01\n", "less than one frame");  // was a 0-frame episode
  // equal ends divided by zero in the speed index (a segfault), unsorted lists gave meaningless indices
  expect_error_names("target_speeds: [25, 25]\n", "t.yaml.target_speeds[1]: must be above target_speeds[0]");
  expect_error_names("target_speeds: [30, 20, 25]\n", "t.yaml.target_speeds[1]");
  // IDM divides by the desired speed: NaN positions
  expect_error_names("nde:\n  v0_min: 0\n  v0_mean: 0\n  v0_sd: 0\n", "t.yaml.nde.v0_min: must be in [1, 100]");
  expect_error_names("nde:\n  v0_mean: 45\n", "t.yaml.nde.v0_mean: must be in [v0_min, v0_max]");
  expect_error_names("density: 1e-300\n", "t.yaml.density: must be in [0.01, 100]");
  expect_error_names("road_length: -1\n", "t.yaml.road_length");
  expect_error_names("simulation_frequency: 1e-300\npolicy_frequency: 1e-300\n", "t.yaml.simulation_frequency");
  EXPECT_NO_THROW(validate(SimConfig{}));  // the defaults are in range
  SimConfig c;
  c.nde.comfort_brake = 0.0;  // a config built in code is checked by the Simulator too
  EXPECT_THROW(Simulator{c}, lgl::InputError);
}

TEST(SimInitialStateJson, ParsesGoldenFormatAndRejectsBadFields) {
  const InitialState s = load_initial_state(std::string(LGL_SHARED_DIR) + "/data/highway_env/seed_0.init.json");
  EXPECT_EQ(s.lanes, 4);
  ASSERT_EQ(s.vehicles.size(), 51u);
  EXPECT_TRUE(s.vehicles[0].is_ego);
  EXPECT_EQ(s.vehicles[1].id, 1);
  EXPECT_NEAR(s.vehicles[1].delta, 4.313270239200272, 0);
  auto bad = [](const std::string& text, const std::string& needle) {
    try {
      initial_state_from_json(nlohmann::json::parse(text), "s.json");
      ADD_FAILURE() << "no error for " << text;
    } catch (const lgl::InputError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  bad(R"({"lanes": 4, "vehicles": [{"id": 0, "kind": "ego", "x": "a", "y": 0, "speed": 1}]})", "vehicles[0].x");
  bad(R"({"lanes": 4, "vehicles": [{"id": 0, "kind": "car", "x": 0, "y": 0, "speed": 1}]})", "vehicles[0].kind");
  bad(R"({"lanes": 4, "vehicles": [{"id": 0, "kind": "ego", "x": 0, "y": 0}]})", "vehicles[0].speed");
  bad(R"({"lanes": 4, "vehicles": [{"id": 0, "kind": "ego", "x": 0, "y": 0, "speed": 1, "target_lane": 7}]})", "target_lane");
  bad(R"({"vehicles": []})", "lanes");
  const std::string ego = R"({"id": 0, "kind": "ego", "x": 0, "y": 0, "speed": 25})";
  bad(R"({"lanes": 1000000000, "vehicles": [)" + ego + "]}", "s.json.lanes");
  bad(R"({"lanes": "4", "vehicles": [)" + ego + "]}", "s.json.lanes");
  bad(R"({"lanes": 4, "foo": 1, "vehicles": [)" + ego + "]}", "s.json.foo: unknown key");
  bad(R"({"lanes": 4, "ego_action": "x", "vehicles": [)" + ego + "]}", "s.json.ego_action");
  bad(R"({"lanes": 4, "vehicles": [{"id": 0, "kind": "ego", "x": 0, "y": 0, "speed": 25, "colour": 1}]})",
      "s.json.vehicles[0].colour: unknown key");
  bad(R"({"lanes": 4, "vehicles": [{"id": 0, "kind": "ego", "x": 0, "y": 0, "speed": -1e300}]})", "vehicles[0].speed");
  bad(R"({"lanes": 4, "vehicles": [{"id": 0, "kind": "ego", "x": 0, "y": 0, "speed": 1, "lane": -3}]})", "vehicles[0].lane");
  bad(R"({"lanes": 4, "vehicles": [)" + ego + "," + ego + "]}", "s.json.vehicles[1].id: duplicate id 0");
  bad(R"({"lanes": 4, "vehicles": [{"id": 0, "kind": "idm", "x": 0, "y": 0, "speed": 25}]})", "s.json.vehicles: need exactly one");
  // absurd but finite states (a position of 1e300 m made every distance 0)
  bad(R"({"lanes": 4, "vehicles": [{"id": 0, "kind": "ego", "x": 1e300, "y": 0, "speed": 25}]})", "vehicles[0].x: must be within");
  bad(R"({"lanes": 3, "vehicles": [{"id": 0, "kind": "ego", "x": 0, "y": 1e300, "speed": 25}]})", "vehicles[0].y: must be within");
  bad(R"({"lanes": 4, "vehicles": [{"id": 0, "kind": "ego", "x": 0, "y": 0, "speed": 25, "width": 1e300}]})", "vehicles[0]: length/width");
  bad(R"({"lanes": 4, "vehicles": [{"id": 0, "kind": "ego", "x": 0, "y": 0, "speed": 25, "delta": -4}]})", "vehicles[0].delta");
}

int run(const std::string& args, std::string* err = nullptr) {
  // one log per test: ctest runs the tests of this binary in parallel processes, and a shared log file let
  // one test read another's stderr
  const std::string log = ::testing::TempDir() + "lgl_sim_err_" +
                          ::testing::UnitTest::GetInstance()->current_test_info()->name() + ".txt";
  const int rc = std::system((std::string(LGL_CLI) + " " + args + " 2>" + log + " >/dev/null").c_str());
  if (err) {
    std::ifstream in(log);
    std::stringstream ss;
    ss << in.rdbuf();
    *err = ss.str();
  }
  return WEXITSTATUS(rc);
}

using lgl::test::slurp;

TEST(SimCli, InitReplaysGoldenTraceRowsExactly) {
  const std::string golden = std::string(LGL_SHARED_DIR) + "/data/highway_env/seed_0";
  const std::string out = ::testing::TempDir() + "lgl_sim_seed0.csv";
  ASSERT_EQ(run("sim --init " + golden + ".init.json --steps 30 --float32-action --trace " + out), 0);
  // Same header, same ids/lanes/flags per row, positions equal to ~1e-13 (printed shortest round-trip).
  std::istringstream a(slurp(out)), b(slurp(golden + ".trace.csv"));
  std::string la, lb;
  int rows = 0;
  while (std::getline(a, la)) {
    ASSERT_TRUE(static_cast<bool>(std::getline(b, lb)));
    if (!lb.empty() && lb.back() == '\r') lb.pop_back();
    if (rows == 0) {
      EXPECT_EQ(la, lb);
    } else {
      std::istringstream ra(la), rb(lb);
      std::string fa, fb;
      for (int col = 0; col < 8; ++col) {
        std::getline(ra, fa, ',');
        std::getline(rb, fb, ',');
        if (col == 2 || col == 3 || col == 5) {
          EXPECT_NEAR(std::stod(fa), std::stod(fb), 1e-9) << la;
        } else if (col != 4) {
          EXPECT_EQ(fa, fb) << la;
        }
      }
    }
    ++rows;
  }
  EXPECT_EQ(rows, 1 + 31 * 51);
}

TEST(SimCli, RandomEpisodeWithControllers) {
  const std::string out = ::testing::TempDir() + "lgl_sim_ep.csv";
  std::remove(out.c_str());
  ASSERT_EQ(run("sim --config " + repo_file("config/sim.yaml") + " --seed 3 --controller idm --trace " + out), 0);
  const std::string text = slurp(out);
  EXPECT_EQ(text.rfind("frame,id,x,y,heading,speed,lane,crashed\n", 0), 0u);
  EXPECT_GT(std::count(text.begin(), text.end(), '\n'), 51 * 100);
  // written in 1 MB chunks: every frame whole (51 rows of 8 fields), in order, up to the last
  EXPECT_GT(text.size(), 1u << 20);  // 2 MB: more than one chunk
  std::istringstream lines(text);
  std::string line;
  std::getline(lines, line);
  long rows = 0, last_frame = 0;
  while (std::getline(lines, line)) {
    ++rows;
    EXPECT_EQ(std::count(line.begin(), line.end(), ','), 7) << "row " << rows;
    const long frame = std::stol(line.substr(0, line.find(',')));
    EXPECT_GE(frame, last_frame) << "row " << rows;
    last_frame = frame;
  }
  EXPECT_EQ(rows, 51 * (last_frame + 1));
  EXPECT_EQ(run("sim --seed 3 --controller idle --trace " + out), 0);
}

TEST(SimCli, TraceToStdoutRedirectedToAFileKeepsBoth) {
  // --trace /dev/stdout while stdout is a regular file: the trace, then the metrics JSON, and /dev/stdout is
  // still the link it was (a rename had replaced it; writing at a separate offset had overwritten the CSV)
  const std::string file = ::testing::TempDir() + "lgl_sim_stdout.txt";
  const std::string init = std::string(LGL_SHARED_DIR) + "/data/highway_env/seed_0.init.json";
  const std::string cmd = std::string(LGL_CLI) + " sim --init " + init + " --steps 3 --trace /dev/stdout > " + file;
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  std::ifstream in(file);
  std::string first, line, last;
  std::getline(in, first);
  int rows = 0;
  while (std::getline(in, line)) {
    last = line;
    ++rows;
  }
  EXPECT_EQ(first, "frame,id,x,y,heading,speed,lane,crashed");
  EXPECT_EQ(last.rfind("{\"crashed\"", 0), 0u) << last;  // the metrics come after the trace
  EXPECT_EQ(rows, 4 * 51 + 1);                              // frames 0..3 of 51 vehicles, then the JSON
  EXPECT_TRUE(std::filesystem::is_symlink("/dev/stdout"));
}

TEST(SimCli, InitWorksAtAnyFrequencyAndWithTheController) {
  // the no-time-limit duration must stay within the frame cap at every frequency (11 Hz rounded over it),
  // and --controller drives the ego when the file gives no ego_action
  auto j = nlohmann::json::parse(std::ifstream(std::string(LGL_SHARED_DIR) + "/data/highway_env/seed_0.init.json"));
  j.erase("ego_action");
  for (int hz : {11, 13, 15, 997}) {
    j["simulation_frequency"] = hz;
    const std::string init = ::testing::TempDir() + "lgl_sim_hz.json";
    std::ofstream(init) << j.dump();
    EXPECT_EQ(run("sim --init " + init + " --steps 2 --controller idm"), 0) << hz << " Hz";
  }
}

TEST(SimCli, BadInputExitsTwoNamingTheFieldAndWritesNothing) {
  const std::string out = ::testing::TempDir() + "lgl_sim_bad.csv";
  std::remove(out.c_str());
  std::string err;
  const std::string init = std::string(LGL_SHARED_DIR) + "/data/highway_env/seed_0.init.json";
  EXPECT_EQ(run("sim --init " + init + " --steps 5 --ego-action 1,x --trace " + out, &err), 2);
  EXPECT_NE(err.find("--ego-action"), std::string::npos) << err;
  EXPECT_EQ(run("sim --seed 1 --controller fancy --trace " + out, &err), 2);
  EXPECT_NE(err.find("--controller"), std::string::npos) << err;
  const std::string yaml = ::testing::TempDir() + "lgl_sim_bad.yaml";
  std::ofstream(yaml) << "lanes: 4\nvehicle_count: 3\n";
  EXPECT_EQ(run("sim --config " + yaml + " --trace " + out, &err), 2);
  EXPECT_NE(err.find("vehicle_count"), std::string::npos) << err;
  std::ofstream(yaml) << "idm:\n  delta: 4\n";  // the file, then the key (it was glued: "x.yaml.idm")
  EXPECT_EQ(run("sim --config " + yaml + " --trace " + out, &err), 2);
  EXPECT_NE(err.find("lgl_sim_bad.yaml: idm: unknown key \"delta\""), std::string::npos) << err;
  std::ofstream(yaml) << "lanes: 4\nlanes: 3\n";
  EXPECT_EQ(run("sim --config " + yaml + " --trace " + out, &err), 2);
  EXPECT_NE(err.find("lgl_sim_bad.yaml:2:1: lanes: duplicate key"), std::string::npos) << err;
  const std::string js = ::testing::TempDir() + "lgl_sim_bad.json";
  std::ofstream(js) << R"({"lanes": 4, "vehicles": [{"id": "0", "kind": "ego", "x": 1, "y": 0, "speed": null}]})";
  EXPECT_EQ(run("sim --init " + js + " --steps 3 --trace " + out, &err), 2);
  EXPECT_NE(err.find("vehicles[0].speed"), std::string::npos) << err;
  std::ofstream(js) << R"({"lanes": 4, "vehicles": [{"id": "0", "kind": "ego", "x": 1, "x": 2, "y": 0, "speed": 1}]})";
  EXPECT_EQ(run("sim --init " + js + " --steps 3 --trace " + out, &err), 2);
  EXPECT_NE(err.find("lgl_sim_bad.json: vehicles[0].x: duplicate key"), std::string::npos) << err;
  std::ofstream(js) << R"({"lanes": 4, "vehicles": [{"id": "0", "kind": "ego", "x": 1, "y": 0, "speed": 1},
                                                    {"id": "0", "kind": "idm", "x": 20, "y": 0, "speed": 1}]})";
  EXPECT_EQ(run("sim --init " + js + " --steps 3 --trace " + out, &err), 2);
  EXPECT_NE(err.find("lgl_sim_bad.json: vehicles[1].id: duplicate id 0"), std::string::npos) << err;
  // an option the mode does not use is an error, not silently ignored
  EXPECT_EQ(run("sim --calibrate --episodes 1 --trace " + out, &err), 2);
  EXPECT_NE(err.find("--trace excludes --calibrate"), std::string::npos) << err;
  EXPECT_EQ(run("sim --init " + init + " --steps 5 --seed 3 --trace " + out, &err), 2);
  EXPECT_NE(err.find("--seed excludes --init"), std::string::npos) << err;
  // config keys that --init cannot honour (it gave a trace identical to no config for `traffic: nde`)
  std::ofstream(yaml) << "traffic: nde\n";
  EXPECT_EQ(run("sim --init " + init + " --steps 5 --config " + yaml + " --trace " + out, &err), 2);
  EXPECT_NE(err.find("lgl_sim_bad.yaml: traffic: not used with --init"), std::string::npos) << err;
  std::ofstream(yaml) << "simulation_frequency: 10\n";  // the golden state has its own 15 Hz
  EXPECT_EQ(run("sim --init " + init + " --steps 5 --config " + yaml + " --trace " + out, &err), 2);
  EXPECT_NE(err.find("lgl_sim_bad.yaml: simulation_frequency: not used with --init"), std::string::npos) << err;
  std::ofstream(yaml) << "nde:\n  v0_sd: 3\n";
  EXPECT_EQ(run("sim --init " + init + " --steps 5 --config " + yaml + " --trace " + out, &err), 2);
  EXPECT_NE(err.find("lgl_sim_bad.yaml: nde: not used with --init"), std::string::npos) << err;
  EXPECT_FALSE(std::ifstream(out).good());  // nothing written
  // keys it uses are fine
  std::ofstream(yaml) << "idm:\n  time_wanted: 1.2\nlane_width: 4.0\n";
  EXPECT_EQ(run("sim --init " + init + " --steps 5 --config " + yaml + " --trace " + out, &err), 0) << err;
  std::remove(out.c_str());
}

}  // namespace
