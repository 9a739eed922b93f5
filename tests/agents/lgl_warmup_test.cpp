// LGL+Lattice episode independence (reset() re-creates the reasoner) and the reasoner warm-up.
#include <gtest/gtest.h>

#include <cstdint>
#include <stdexcept>

#include "lgl/agents/episode.hpp"
#include "lgl/agents/lgl_agent.hpp"
#include "lgl/reasoning/reasoner.hpp"
#include "lgl/sim/simulator.hpp"

using namespace lgl;

namespace {

agents::LglAgentParams lgl_params(bool warm_up = true) {
  agents::LglAgentParams p;
  p.reasoning.horizon = agents::kLglHorizon;  // the CLI default (docs/agents.md)
  p.reasoning.time_budget = 0.0;  // no wall-clock cut-off: results do not depend on the machine
  p.warm_up = warm_up;
  return p;
}

// A short high-density episode (12 s of the paper's setting).
agents::EpisodeResult run(agents::LglLatticeAgent& agent, std::uint64_t seed) {
  sim::SimConfig config = agents::paper_sim_config(1.0, seed);
  config.duration = 12.0;
  sim::Simulator simulator(config);
  return agents::run_episode(simulator, agent, seed);
}

// Everything but wall times.
void expect_same_episode(const agents::EpisodeResult& a, const agents::EpisodeResult& b) {
  ASSERT_EQ(a.trace.size(), b.trace.size());
  for (std::size_t i = 0; i < a.trace.size(); ++i) {
    const agents::TraceRow& r = a.trace[i];
    const agents::TraceRow& q = b.trace[i];
    ASSERT_EQ(r.frame, q.frame) << i;
    ASSERT_EQ(r.x, q.x) << i;
    ASSERT_EQ(r.y, q.y) << i;
    ASSERT_EQ(r.speed, q.speed) << i;
    ASSERT_EQ(r.lane, q.lane) << i;
    ASSERT_EQ(r.target_lane, q.target_lane) << i;
    ASSERT_EQ(r.acceleration, q.acceleration) << i;
    ASSERT_EQ(r.steering, q.steering) << i;
    ASSERT_EQ(r.reasoned, q.reasoned) << i;
    ASSERT_EQ(r.fallback, q.fallback) << i;
  }
  EXPECT_EQ(a.metrics.mean_speed, b.metrics.mean_speed);
  EXPECT_EQ(a.metrics.min_ttc_front, b.metrics.min_ttc_front);
  EXPECT_EQ(a.metrics.lane_changes, b.metrics.lane_changes);
  EXPECT_EQ(a.metrics.rss_violation_frames, b.metrics.rss_violation_frames);
  EXPECT_EQ(a.metrics.crashed, b.metrics.crashed);
  EXPECT_EQ(a.counters.cycles, b.counters.cycles);
  EXPECT_EQ(a.counters.reasoning_calls, b.counters.reasoning_calls);
  EXPECT_EQ(a.counters.reused_cycles, b.counters.reused_cycles);
  EXPECT_EQ(a.counters.planner_calls, b.counters.planner_calls);
  EXPECT_EQ(a.counters.fallbacks, b.counters.fallbacks);
  EXPECT_EQ(a.counters.plan_failures, b.counters.plan_failures);
}

}  // namespace

TEST(LglWarmup, AnEpisodeDoesNotDependOnTheEpisodesBeforeIt) {
  agents::LglLatticeAgent reused(lgl_params());
  const agents::EpisodeResult first = run(reused, 2);
  ASSERT_GT(first.counters.reasoning_calls, 0);
  const agents::EpisodeResult second = run(reused, 5);
  agents::LglLatticeAgent fresh(lgl_params());
  const agents::EpisodeResult alone = run(fresh, 5);
  ASSERT_GT(alone.counters.reasoning_calls, 0);
  expect_same_episode(second, alone);
  // The counters are those of episode 5 alone (reset() cleared episode 2's).
  EXPECT_EQ(second.counters.cycles, static_cast<long>(second.trace.size()));
}

TEST(LglWarmup, WarmUpGroundsEveryShapeTheEpisodeMeetsAndChangesNoDecision) {
  agents::LglLatticeAgent warm(lgl_params(true));
  const agents::EpisodeResult with = run(warm, 3);
  agents::LglLatticeAgent cold(lgl_params(false));
  const agents::EpisodeResult without = run(cold, 3);
  // Without warm-up the first reasoning call at least grounds its shape; with it no call does.
  EXPECT_EQ(warm.grounding_calls(), 0);
  EXPECT_GT(warm.warmup_ms(), 0.0);
  EXPECT_GE(cold.grounding_calls(), 1);
  EXPECT_EQ(cold.warmup_ms(), 0.0);
  // Groundings only move time: the decisions (candidates per (action, S1) class) are the same.
  expect_same_episode(with, without);
}

TEST(LglWarmup, WarmUpSnapshotsAreValidAndShapedLikeTheSelection) {
  const htsl::SelectionParams selection;
  const htsl::RssParams rss;
  for (int lanes = 1; lanes <= 5; ++lanes) {
    for (int others = 0; others <= 2 * lanes; ++others) {
      const htsl::Scenario sc = agents::warm_up_snapshot(others, lanes, selection, rss);
      ASSERT_EQ(sc.cars.size(), static_cast<std::size_t>(others + 1)) << lanes << " lanes";
      ASSERT_EQ(sc.states.size(), 1u);
      EXPECT_EQ(sc.cars[0], "ego");
      EXPECT_EQ(sc.num_lanes, lanes);
      EXPECT_NO_THROW(htsl::validate(sc));
      reasoning::ReasoningProblem problem;
      problem.snapshot = sc;
      EXPECT_NO_THROW(reasoning::validate(problem)) << others << " cars, " << lanes << " lanes";
      // At most one car ahead and one behind per lane (what select_cars can give).
      std::vector<int> per_lane(lanes, 0);
      for (std::size_t i = 1; i < sc.cars.size(); ++i) ++per_lane.at(sc.states[0].lane[i]);
      for (int n : per_lane) EXPECT_LE(n, 2);
    }
    EXPECT_THROW(agents::warm_up_snapshot(2 * lanes + 1, lanes, selection, rss), std::invalid_argument);
  }
  EXPECT_THROW(agents::warm_up_snapshot(-1, 4, selection, rss), std::invalid_argument);
  EXPECT_THROW(agents::warm_up_snapshot(0, 0, selection, rss), std::invalid_argument);
  htsl::SelectionParams no_range;
  no_range.front_range = 0.0;
  EXPECT_THROW(agents::warm_up_snapshot(3, 4, no_range, rss), std::invalid_argument);
}

TEST(LglWarmup, APreparedShapeIsSolvedWithoutGrounding) {
  // Independent of the agent: a warm-up snapshot of 4 cars prepares the shape of a different snapshot
  // of 4 cars (other lanes and classes), which then solves with no grounding time.
  reasoning::ReasoningParams params;
  params.horizon = 8;
  params.time_budget = 0.0;
  reasoning::Reasoner reasoner(params);
  reasoning::ReasoningProblem warm;
  warm.snapshot = agents::warm_up_snapshot(3, 4, htsl::SelectionParams{}, htsl::RssParams{});
  reasoner.prepare(warm);
  const std::vector<htsl::Car> cars = {{"ego", 2, 100.0, 28.0, 5.0},
                                       {"a", 2, 130.0, 20.0, 5.0},
                                       {"b", 3, 90.0, 30.0, 5.0},
                                       {"c", 1, 180.0, 26.0, 5.0}};
  reasoning::ReasoningProblem real;
  real.snapshot = htsl::make_snapshot(htsl::select_cars(cars, 4), 4, htsl::RssParams{});
  ASSERT_EQ(real.snapshot.cars.size(), 4u);
  const reasoning::ReasoningResult r = reasoner.solve(real);
  EXPECT_EQ(r.stats.ground_ms, 0.0);
  EXPECT_FALSE(r.candidates.empty());
  // A shape not prepared (5 cars) grounds.
  std::vector<htsl::Car> five = cars;
  five.push_back({"d", 0, 95.0, 25.0, 5.0});
  real.snapshot = htsl::make_snapshot(htsl::select_cars(five, 4), 4, htsl::RssParams{});
  ASSERT_EQ(real.snapshot.cars.size(), 5u);
  EXPECT_GT(reasoner.solve(real).stats.ground_ms, 0.0);
}
