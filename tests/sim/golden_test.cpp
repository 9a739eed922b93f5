// Golden traces: the simulator replays HighwayEnv highway-v0 runs from their exact initial states.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "lgl/sim/config.hpp"
#include "lgl/sim/simulator.hpp"

namespace {

using namespace lgl::sim;

struct Row {
  double x, y, heading, speed;
  int lane;
  bool crashed;
};
using Trace = std::map<int, std::map<int, Row>>;  // frame -> id -> row

std::string golden(int seed, const char* ext) {
  return std::string(LGL_SHARED_DIR) + "/data/highway_env/seed_" + std::to_string(seed) + ext;
}

Trace read_trace(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << path;
  std::string line;
  std::getline(in, line);
  if (!line.empty() && line.back() == '\r') line.pop_back();  // the golden files have CRLF endings
  EXPECT_EQ(line, "frame,id,x,y,heading,speed,lane,crashed");
  Trace t;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::stringstream ss(line);
    std::string c;
    std::vector<std::string> f;
    while (std::getline(ss, c, ',')) f.push_back(c);
    if (f.size() != 8) {
      ADD_FAILURE() << "bad row " << line;
      continue;
    }
    t[std::stoi(f[0])][std::stoi(f[1])] =
        Row{std::stod(f[2]), std::stod(f[3]), std::stod(f[4]), std::stod(f[5]), std::stoi(f[6]), f[7] == "1"};
  }
  return t;
}

struct Replay {
  double max_err_150 = 0.0;     // max |dx|,|dy|,|dv| over frames 0..150
  double max_err_all = 0.0;     // same over the whole trace
  int lane_mismatches = 0;      // (frame, vehicle) pairs with a different lane, whole trace
  int crash_mismatches = 0;
  int frames = 0;
  bool ego_crashed = false;
  int lane_changes = 0;         // lane-index changes in our replay (printed per seed by the test)
  int golden_lane_changes = 0;
};

Replay replay(int seed, bool float32_action) {
  std::ifstream in(golden(seed, ".init.json"));
  nlohmann::json j;
  in >> j;
  const InitialState st = initial_state_from_json(j, "seed");
  SimConfig cfg;
  cfg.policy_frequency = cfg.simulation_frequency = j["simulation_frequency"].get<double>();
  cfg.duration = 1e6;
  cfg.float32_action = float32_action;
  cfg.max_acceleration = 5.0;  // HighwayEnv ContinuousAction default range
  Simulator sim(cfg);
  sim.reset(st);
  const EgoCommand cmd = EgoCommand::continuous(j["ego_action"]["acc"].get<double>(), j["ego_action"]["steer"].get<double>());
  const Trace g = read_trace(golden(seed, ".trace.csv"));
  Replay r;
  const int last = g.rbegin()->first;
  Observation o;
  std::map<int, int> prev_lane, prev_golden;
  for (int f = 0; f <= last; ++f) {
    if (f > 0) sim.step_frame(f == 1 ? &cmd : nullptr);
    sim.observe(o);
    std::vector<VehicleState> all{o.ego};
    all.insert(all.end(), o.others.begin(), o.others.end());
    EXPECT_EQ(all.size(), g.at(f).size());
    for (const VehicleState& u : all) {
      const Row& w = g.at(f).at(u.id);
      const double e = std::max({std::abs(u.x - w.x), std::abs(u.y - w.y), std::abs(u.speed - w.speed)});
      if (f <= 150) r.max_err_150 = std::max(r.max_err_150, e);
      r.max_err_all = std::max(r.max_err_all, e);
      r.lane_mismatches += u.lane != w.lane;
      if (f > 0) {
        r.lane_changes += u.lane != prev_lane[u.id];
        r.golden_lane_changes += w.lane != prev_golden[u.id];
      }
      prev_lane[u.id] = u.lane;
      prev_golden[u.id] = w.lane;
      r.crash_mismatches += u.crashed != w.crashed;
    }
  }
  r.frames = last;
  r.ego_crashed = sim.crashed();
  return r;
}

class SimGoldenTrace : public ::testing::TestWithParam<int> {};

TEST_P(SimGoldenTrace, MatchesHighwayEnvWithinOneMicrometre) {
  const Replay r = replay(GetParam(), /*float32_action=*/true);
  // The figures of docs/sim.md's golden-trace table.
  std::printf("seed %d: %d frames, max error %.2g m (all frames), lane changes %d (golden %d)\n", GetParam(),
              r.frames, r.max_err_all, r.lane_changes, r.golden_lane_changes);
  EXPECT_LT(r.max_err_150, 1e-6);
  EXPECT_LT(r.max_err_all, 1e-9);  // measured <= 2.3e-13 over every whole trace (printed above)
  EXPECT_EQ(r.lane_mismatches, 0);  // every lane-change decision matches, whole trace
  EXPECT_GE(r.golden_lane_changes, 10);  // the traces do exercise MOBIL
  EXPECT_EQ(r.lane_changes, r.golden_lane_changes);
  EXPECT_EQ(r.crash_mismatches, 0);
  EXPECT_TRUE(r.ego_crashed);  // the ego's crash is detected on the golden trace's last frame
}

TEST_P(SimGoldenTrace, PlainDoubleActionStillWithinToleranceFor150Frames) {
  // Without float32 quantisation of the action (0.5 vs 0.50000000745 m/s^2) seeds 3/4 drift by ~4e-7 m.
  const Replay r = replay(GetParam(), /*float32_action=*/false);
  std::printf("seed %d, plain double action: max error %.2g m (frames <= 150), %.2g m (all frames)\n",
              GetParam(), r.max_err_150, r.max_err_all);
  EXPECT_LT(r.max_err_150, 1e-6);
  EXPECT_EQ(r.lane_mismatches, 0);
}

INSTANTIATE_TEST_SUITE_P(Seeds, SimGoldenTrace, ::testing::Values(0, 1, 2, 3, 4));

TEST(SimGoldenTrace, CrashFrameMatches) {
  // The simulator stops (done) exactly on the frame where HighwayEnv detected the ego crash.
  for (int seed : {0, 2}) {
    std::ifstream in(golden(seed, ".init.json"));
    nlohmann::json j;
    in >> j;
    SimConfig cfg;
    cfg.policy_frequency = 15;
    cfg.duration = 1e6;
    Simulator sim(cfg);
    sim.reset(initial_state_from_json(j, "seed"));
    const EgoCommand cmd = EgoCommand::continuous(0.0, 0.0);
    while (!sim.done()) sim.step(cmd);
    const Trace g = read_trace(golden(seed, ".trace.csv"));
    EXPECT_EQ(sim.frame(), g.rbegin()->first) << "seed " << seed;
  }
}

}  // namespace
