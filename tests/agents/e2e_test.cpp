#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include "lgl/agents/episode.hpp"
#include "lgl/agents/idm_mobil_agent.hpp"
#include "lgl/agents/lgl_agent.hpp"
#include "lgl/sim/simulator.hpp"
#include "lgl/util/command.hpp"

using namespace lgl;

namespace {
agents::LglAgentParams lgl_params() {
  agents::LglAgentParams p;
  p.reasoning.horizon = agents::kLglHorizon;  // the CLI default (docs/agents.md)
  p.reasoning.time_budget = 0.0;  // no wall-clock cut-off: the episode is the same on every machine
  return p;
}
// Above the 30 m/s target: the lattice's 0.5 m/s cap tolerance plus tracking error [m/s].
constexpr double kSpeedTolerance = 1.0;
}  // namespace

// The paper's high-density setting: 60 s, NDE traffic, density 1.0, 15 Hz control. The full
// 10-episode check is `scripts`-free: `for s in $(seq 1 10); do lgl run --agent lgl --seed $s; done`.
TEST(EndToEnd, LglLatticeAtHighDensityNeverCollidesNorBreaksR0) {
  int lane_changes = 0;
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    sim::Simulator simulator(agents::paper_sim_config(1.0, seed));
    agents::LglLatticeAgent agent(lgl_params());
    const agents::EpisodeResult r = agents::run_episode(simulator, agent, seed);
    EXPECT_FALSE(r.metrics.crashed) << "seed " << seed;
    EXPECT_TRUE(r.metrics.success) << "seed " << seed;
    EXPECT_NEAR(r.metrics.time, 60.0, 1e-6) << "seed " << seed;
    EXPECT_EQ(r.metrics.rss_violation_frames, 0) << "seed " << seed;
    EXPECT_GT(r.metrics.mean_speed, 20.0) << "seed " << seed;
    // Speed rule (docs/planning.md "Speed cap"): plans stay <= 30 + 0.5 m/s, tracking adds little.
    // Before the cap and the pursuit-preview fix the ego reached 38.6-39.1 m/s on these seeds.
    double v_max = 0.0;
    for (const auto& row : r.trace) v_max = std::max(v_max, row.speed);
    EXPECT_LE(v_max, 30.0 + kSpeedTolerance) << "seed " << seed;
    // Bookkeeping: a cycle keeps the executing S1 or reasons (or both: a failed reuse reasons again);
    // both happen, and keeping S1 spares most reasoning calls.
    const agents::AgentCounters& c = r.counters;
    EXPECT_EQ(c.cycles, static_cast<long>(r.trace.size()));
    EXPECT_GT(c.reused_cycles, 0) << "seed " << seed;
    EXPECT_GT(c.reasoning_calls, 0) << "seed " << seed;
    EXPECT_LT(c.reasoning_calls, c.cycles / 2) << "seed " << seed;
    long by_reason = 0;
    for (long n : c.fallbacks) by_reason += n;
    EXPECT_EQ(by_reason, c.fallback_cycles);
    long traced_fallbacks = 0;
    for (const auto& row : r.trace) traced_fallbacks += row.fallback.empty() ? 0 : 1;
    EXPECT_EQ(traced_fallbacks, c.fallback_cycles);
    EXPECT_LT(c.fallback_cycles, c.cycles / 2) << "seed " << seed;
    lane_changes += r.metrics.lane_changes;
    // The simulator's lane-change directions and lane shares against the step trace (one row per frame at
    // the paper's 15 Hz control): lane 0 is the leftmost, so a smaller index is a move left.
    ASSERT_EQ(static_cast<int>(r.trace.size()), r.metrics.frames);
    int left = 0, right = 0;
    double lane_sum = r.trace.front().lane, mean_lane_of_shares = 0.0;
    for (std::size_t i = 1; i < r.trace.size(); ++i) {
      left += r.trace[i].lane < r.trace[i - 1].lane;
      right += r.trace[i].lane > r.trace[i - 1].lane;
      lane_sum += r.trace[i].lane;
    }
    for (std::size_t l = 0; l < r.metrics.lane_time_share.size(); ++l)
      mean_lane_of_shares += static_cast<double>(l) * r.metrics.lane_time_share[l];
    EXPECT_EQ(r.metrics.lane_changes_left, left) << "seed " << seed;
    EXPECT_EQ(r.metrics.lane_changes_right, right) << "seed " << seed;
    EXPECT_NEAR(mean_lane_of_shares, lane_sum / static_cast<double>(r.trace.size()), 1e-9) << "seed " << seed;
  }
  // Before lane-change commitment the LGL ego completed no lane change on these seeds (abandoned
  // mid-change); the simulator counts changes of the ego's lane index.
  EXPECT_GE(lane_changes, 2);
}

TEST(EndToEnd, SameSeedGivesTheSameEpisode) {
  auto once = [] {
    sim::Simulator simulator(agents::paper_sim_config(1.0, 4));
    agents::LglLatticeAgent agent(lgl_params());
    return agents::run_episode(simulator, agent, 4);
  };
  const auto a = once();
  const auto b = once();
  ASSERT_EQ(a.trace.size(), b.trace.size());
  for (std::size_t i = 0; i < a.trace.size(); ++i) {
    ASSERT_EQ(a.trace[i].x, b.trace[i].x) << i;
    ASSERT_EQ(a.trace[i].acceleration, b.trace[i].acceleration) << i;
  }
}

TEST(EndToEnd, IdmMobilBaselineDrivesWithoutCrashing) {
  sim::Simulator simulator(agents::paper_sim_config(1.0, 1));
  agents::IdmMobilAgent agent;
  const auto r = agents::run_episode(simulator, agent, 1);
  EXPECT_FALSE(r.metrics.crashed);
  EXPECT_NEAR(r.metrics.time, 60.0, 1e-6);
  EXPECT_EQ(r.trace.size(), 900u);
  EXPECT_GT(r.metrics.mean_speed, 15.0);
  EXPECT_LE(r.metrics.mean_speed, 30.5);  // IDM never aims above its 30 m/s target
  EXPECT_EQ(r.counters.fallback_cycles, 0);
}

TEST(EndToEnd, LatticeBaselineRunsAndCountsItsFallbacks) {
  sim::Simulator simulator(agents::paper_sim_config(1.0, 1));
  auto agent = agents::make_agent("lattice");
  const auto r = agents::run_episode(simulator, *agent, 1);
  EXPECT_EQ(r.counters.planner_calls, r.counters.cycles);
  long traced = 0;
  for (const auto& row : r.trace) traced += row.fallback == "no_trajectory" ? 1 : 0;
  EXPECT_EQ(traced, r.counters.fallbacks[static_cast<int>(agents::FallbackReason::kNoTrajectory)]);
  EXPECT_GT(r.trace.size(), 10u);
  // Same lattice parameters, so the same speed cap (its default region samples end speeds to 40 m/s).
  for (const auto& row : r.trace) EXPECT_LE(row.speed, 30.0 + kSpeedTolerance) << "t " << row.time;
}

TEST(Cli, RunWritesATraceAndRejectsBadInput) {
  const std::string dir = std::string(::testing::TempDir()) + "lgl_run_test";
  const std::string cmd = std::string(LGL_CLI) + " run --agent idm-mobil --seed 2 --out " + dir + " > /dev/null 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  std::ifstream trace(dir + "/trace.csv");
  ASSERT_TRUE(trace.good());
  std::string header;
  std::getline(trace, header);
  EXPECT_EQ(header.rfind("frame,time,x,y,speed", 0), 0u);
  int rows = 0;
  for (std::string line; std::getline(trace, line);) ++rows;
  EXPECT_EQ(rows, 900);  // 60 s at 15 Hz
  const auto [bad_out, bad_status] = lgl::run_command(std::string(LGL_CLI) + " run --agent nope 2>&1");
  EXPECT_EQ(bad_status, 2);
  EXPECT_NE(bad_out.find("--agent"), std::string::npos) << bad_out;
  EXPECT_NE(bad_out.find("dqn"), std::string::npos) << bad_out;  // every agent `lgl run` accepts is named
  const std::string bad_density = std::string(LGL_CLI) + " run --agent idm-mobil --density -1 > /dev/null 2>&1";
  EXPECT_EQ(WEXITSTATUS(std::system(bad_density.c_str())), 2);
  // checked before the episode: a horizon that would hang the reasoner, a budget past the clock's range
  // (-1 wrapped to 2^64-1; --episodes is for dqn; --w3 2e6 made every reasoning call fail, 900 fallbacks)
  for (const char* opt : {"--horizon 100000", "--time-budget 1e12", "--time-budget nan", "--seed -1", "--episodes 3",
                          "--w3 2e6", "--out ''"}) {
    const auto [out, status] = lgl::run_command(std::string(LGL_CLI) + " run --agent lgl " + opt + " 2>&1");
    EXPECT_EQ(status, 2) << opt << ": " << out;
    const std::string option = std::string(opt).substr(0, std::string(opt).find(' '));
    EXPECT_NE(out.find(option), std::string::npos) << opt << ": " << out;  // the message names the option
  }
  // Integers are decimal: CLI11 alone ran seed 8 for "010", 16 for "0x10" and 2^64-1 for 2^64.
  // An unsigned option takes no '-', not even "-0" (as in the YAML configs).
  for (const char* opt : {"--seed -0", "--seed 0x10", "--seed 18446744073709551616", "--seed 9223372036854775808", "--seed 1e3",
                          "--horizon 0x8", "--density 0x1p-1", "--density 0x1", "--w3 0x0"}) {  // strtod's hex floats
    const auto [out, status] = lgl::run_command(std::string(LGL_CLI) + " run --agent idm-mobil " + opt + " 2>&1");
    EXPECT_EQ(status, 2) << opt << ": " << out;
    EXPECT_NE(out.find(std::string(opt).substr(0, std::string(opt).find(' '))), std::string::npos) << opt << ": " << out;
  }
  // an unknown command is named, with the commands there are (CLI11 said only "A subcommand is required")
  const auto [unknown, unknown_status] = lgl::run_command(std::string(LGL_CLI) + " bogus 2>&1");
  EXPECT_EQ(unknown_status, 2);
  EXPECT_NE(unknown.find("unknown command 'lgl bogus'"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("reason"), std::string::npos) << unknown;
  const auto [unknown2, unknown2_status] = lgl::run_command(std::string(LGL_CLI) + " experiment bogus 2>&1");
  EXPECT_EQ(unknown2_status, 2);
  EXPECT_NE(unknown2.find("unknown command 'lgl experiment bogus' (commands: table1, preferences, summary"),
            std::string::npos) << unknown2;
  const auto [no_trace, no_trace_status] = lgl::run_command(std::string(LGL_CLI) + " sim --seed 1 --trace '' 2>&1");
  EXPECT_EQ(no_trace_status, 2);
  EXPECT_NE(no_trace.find("--trace: empty path"), std::string::npos) << no_trace;
  const auto [padded, padded_status] = lgl::run_command(std::string(LGL_CLI) + " run --agent idm-mobil --seed 010 2>&1");
  EXPECT_EQ(padded_status, 0) << padded;
  EXPECT_NE(padded.find("seed 10 "), std::string::npos) << padded;  // decimal ten, not octal eight
}
