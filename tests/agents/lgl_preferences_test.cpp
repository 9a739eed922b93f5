// User preferences reach the LGL agent's reasoning (LglAgentParams::preferences).
#include <gtest/gtest.h>

#include <cstdint>

#include "lgl/agents/episode.hpp"
#include "lgl/agents/lgl_agent.hpp"
#include "lgl/htsl/parser.hpp"
#include "lgl/sim/simulator.hpp"

using namespace lgl;

namespace {

// Counts, over a short episode, the reasoning calls whose result has a candidate that earns preference
// utility (the cycles that reused the last result are not counted again).
int calls_with_preference_utility(const std::vector<htsl::Preference>& prefs, std::uint64_t seed) {
  agents::LglAgentParams p;
  p.reasoning.horizon = 8;
  p.reasoning.time_budget = 0.0;
  p.preferences = prefs;
  agents::LglLatticeAgent agent(p);
  sim::SimConfig config = agents::paper_sim_config(1.0, seed);
  config.duration = 10.0;
  sim::Simulator simulator(config);
  int with_utility = 0;
  long calls_seen = 0;
  agents::run_episode(simulator, agent, seed, [&](const sim::Simulator&, const sim::Observation&, const agents::Agent&) {
    if (agent.counters().reasoning_calls == calls_seen) return;
    calls_seen = agent.counters().reasoning_calls;
    for (const auto& c : agent.last_reasoning().candidates)
      if (c.u_pref != 0) {
        ++with_utility;
        break;
      }
  });
  return with_utility;
}

TEST(LglPreferences, PreferencesReachTheReasoner) {
  // "prefer the leftmost lane" earns +1 for scenarios that end on lane 0: some candidates earn it.
  const auto leftmost = htsl::parse_preferences("1 : F G on(ego, leftmost)", "test");
  EXPECT_GT(calls_with_preference_utility(leftmost, 3), 0);
  EXPECT_EQ(calls_with_preference_utility({}, 3), 0);
}

TEST(LglPreferences, APreferenceNamingAnAbsentCarIsACountedFallbackNotACrash) {
  // The warm-up snapshots and the observed cars lack "nosuchcar": every reasoning call is ill-formed.
  agents::LglAgentParams p;
  p.reasoning.horizon = 8;
  p.reasoning.time_budget = 0.0;
  p.preferences = htsl::parse_preferences("1 : on(nosuchcar, 0)", "test");
  agents::LglLatticeAgent agent(p);
  sim::SimConfig config = agents::paper_sim_config(1.0, 2);
  config.duration = 3.0;
  sim::Simulator simulator(config);
  agents::EpisodeResult result;
  EXPECT_NO_THROW(result = agents::run_episode(simulator, agent, 2));
  EXPECT_GT(agent.counters().fallbacks[static_cast<int>(agents::FallbackReason::kReasonerError)], 0);
  EXPECT_EQ(agent.counters().cycles, static_cast<long>(result.trace.size()));
}

}  // namespace
