#include <cstdint>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "lgl/agents/episode.hpp"
#include "lgl/agents/lgl_agent.hpp"
#include "lgl/guidance/measure.hpp"
#include "lgl/sim/simulator.hpp"
#include "../common/scenes.hpp"

using namespace lgl;

namespace {

using lgl::test::highway;
using lgl::test::vehicle;

// LGL+Lattice as in `lgl run`, without a time budget (deterministic).
agents::LglLatticeAgent deterministic_lgl() {
  agents::LglAgentParams p;
  p.reasoning.time_budget = 0.0;
  return agents::LglLatticeAgent(p);
}

struct DriveRun {
  std::vector<double> y;      // ego y after each step [m]
  std::vector<int> lane;      // ego lane after each step
  double ego_x = 0.0;         // at the end [m]
  double slow_x = 0.0;        // slow car at the end [m]
  bool crashed = false;
  int rss_frames = 0;
  int longest_commit = 0;     // most consecutive cycles that followed the lane change under way
};

// Three lanes; the ego (lane 1, 28 m/s) closes on a car keeping 18 m/s in its lane 80 m ahead;
// lanes 0 and 2 are free. The only way to keep a high speed is to change lanes.
DriveRun drive_behind_slow_car(bool commit, double seconds) {
  // Traffic on the free lanes that the ego passes or that passes it: the logical snapshot changes
  // (distance classes, cars entering the selection) while the lane change is under way.
  sim::Simulator simulator = highway(seconds, {vehicle(0, 100.0, 1, 28.0, /*is_ego=*/true), vehicle(1, 180.0, 1, 18.0),
                                                   vehicle(2, 60.0, 0, 31.0), vehicle(3, 140.0, 2, 24.0)});

  agents::LglAgentParams p;
  p.reasoning.horizon = 8;
  p.reasoning.time_budget = 0.0;
  p.commit_lane_change = commit;
  agents::LglLatticeAgent agent(p);
  agent.reset();
  DriveRun run;
  sim::Observation obs;
  int commit_run = 0;
  while (!simulator.done()) {
    simulator.observe(obs);
    const long committed_before = agent.counters().committed_cycles;
    simulator.step(agent.act(obs));
    commit_run = agent.counters().committed_cycles > committed_before ? commit_run + 1 : 0;
    run.longest_commit = std::max(run.longest_commit, commit_run);
    simulator.observe(obs);
    run.y.push_back(obs.ego.y);
    run.lane.push_back(obs.ego.lane);
    run.rss_frames += simulator.frame_metrics().rss_violation ? 1 : 0;
    for (const sim::VehicleState& v : obs.others)
      if (v.id == 1) run.slow_x = v.x;
    run.ego_x = obs.ego.x;
  }
  run.crashed = simulator.crashed();
  return run;
}

}  // namespace

// A completed lane change: the ego leaves lane 1 and then stays settled (|y - centre| < 0.5 m) on
// another lane's centre for at least 1 s (15 steps). Checked on the trace, not on agent counters.
TEST(LaneChange, LglEgoCompletesALaneChangeAroundASlowCar) {
  const DriveRun run = drive_behind_slow_car(/*commit=*/true, 20.0);
  ASSERT_FALSE(run.crashed);
  EXPECT_EQ(run.rss_frames, 0);
  int settled_other_lane = 0, longest = 0;
  for (std::size_t i = 0; i < run.y.size(); ++i) {
    const int lane = run.lane[i];
    const bool settled = lane != 1 && std::abs(run.y[i] - 4.0 * lane) < 0.5;
    settled_other_lane = settled ? settled_other_lane + 1 : 0;
    longest = std::max(longest, settled_other_lane);
  }
  EXPECT_GE(longest, 15) << "the ego never settled on another lane for 1 s";
  // No aborted lane change: an excursion of more than 1 m from a lane centre that comes back to the
  // same lane centre (the symptom of re-reasoning mid-change and the fallback steering back).
  int aborted = 0, settled_lane = 1;
  double excursion = 0.0;
  for (std::size_t i = 0; i < run.y.size(); ++i) {
    const double off = std::abs(run.y[i] - 4.0 * run.lane[i]);
    excursion = std::max(excursion, std::abs(run.y[i] - 4.0 * settled_lane));
    if (off < 0.3) {
      if (run.lane[i] == settled_lane && excursion > 1.0) ++aborted;
      settled_lane = run.lane[i];
      excursion = 0.0;
    }
  }
  EXPECT_EQ(aborted, 0);
  // And it got past the slow car (18 m/s for 20 s: the ego had to overtake to be ahead).
  EXPECT_GT(run.ego_x, run.slow_x);
  // The lane change is followed to its end, cycle after cycle (a change lasts 1-4 s, 15 cycles a second).
  // The hold compared the ego with the plan's first sample at or after now, up to 2/30 s ahead (2 m at
  // 28 m/s), so the second committed cycle in a row always failed its 1 m test: runs of at most 1.
  EXPECT_GE(run.longest_commit, 10);
}

// Review 27 F2: during a committed lane change a car of the executing snapshot leaves the observation (as a
// sensor range would drop it) for one cycle. act() threw "guidance: S1 car 'v1' is not among the observed
// cars" from recomputing S1's area; now the commitment ends and the cycle re-reasons. A car outside the
// snapshot (car 2, behind on lane 0 beyond the selection) leaves the commitment alone.
TEST(LaneChange, ACarLeavingTheObservationMidChangeEndsTheCommitmentWithoutAThrow) {
  for (const int drop_id : {1, 2, 3}) {
    SCOPED_TRACE(::testing::Message() << "car " << drop_id << " leaves");
    sim::Simulator simulator = highway(8.0, {vehicle(0, 100.0, 1, 28.0, /*is_ego=*/true), vehicle(1, 180.0, 1, 18.0),
                                             vehicle(2, 60.0, 0, 31.0), vehicle(3, 140.0, 2, 24.0)});
    agents::LglLatticeAgent agent = deterministic_lgl();
    agent.reset();
    sim::Observation obs;
    bool dropped = false;
    while (!simulator.done()) {
      simulator.observe(obs);
      const bool committed = agent.counters().committed_cycles > 0;
      if (committed && !dropped) {
        dropped = true;
        const auto gone = std::find_if(obs.others.begin(), obs.others.end(),
                                       [&](const sim::VehicleState& v) { return v.id == drop_id; });
        ASSERT_NE(gone, obs.others.end());
        obs.others.erase(gone);
        const long committed_before = agent.counters().committed_cycles;
        sim::EgoCommand command;
        ASSERT_NO_THROW(command = agent.act(obs));
        EXPECT_TRUE(std::isfinite(command.acceleration) && std::isfinite(command.steering));
        if (drop_id == 2) {
          EXPECT_FALSE(agent.last_step().reasoned) << "a car outside the snapshot ended the commitment";
          EXPECT_EQ(agent.counters().committed_cycles, committed_before + 1);
        } else {
          EXPECT_TRUE(agent.last_step().reasoned) << "the commitment survived a car of its snapshot leaving";
          EXPECT_EQ(agent.counters().committed_cycles, committed_before);
        }
        simulator.step(command);
        continue;
      }
      simulator.step(agent.act(obs));
    }
    EXPECT_TRUE(dropped) << "the scene never reached a committed lane change";
    EXPECT_FALSE(simulator.crashed());
  }
}

// Two cars crashed into each other stand on the ego's lane (HighwayEnv stops crashed cars); lanes 0 and 2
// are free. An ego that had to slow down behind them (10 m/s, 30 m behind) must leave the lane and go on.
// Before the guidance area reached down to low speeds (GuidanceParams::low_speed_margin) every area was
// empty there (the RSS distance to a stopped car at the paper's lowest target speed, 15 m/s, is 25.55 m)
// and the emergency policy held the ego behind the crash to the end of the episode, creeping backwards.
TEST(LaneChange, LglEgoLeavesALaneBlockedByACrash) {
  // the two cars overlap: they crash in the first step and stay
  sim::Simulator simulator =
      highway(20.0, {vehicle(0, 100.0, 1, 10.0, /*is_ego=*/true), vehicle(1, 130.0, 1, 0.0), vehicle(2, 133.0, 1, 0.0)});
  agents::LglLatticeAgent agent = deterministic_lgl();
  agent.reset();
  sim::Observation obs;
  double min_speed = 10.0, crash_x = 0.0;
  int rss_frames = 0;
  while (!simulator.done()) {
    simulator.observe(obs);
    simulator.step(agent.act(obs));
    simulator.observe(obs);
    min_speed = std::min(min_speed, obs.ego.speed);
    rss_frames += simulator.frame_metrics().rss_violation ? 1 : 0;
    for (const sim::VehicleState& v : obs.others) crash_x = std::max(crash_x, v.x);
  }
  ASSERT_FALSE(simulator.crashed());
  EXPECT_EQ(rss_frames, 0);
  EXPECT_GE(min_speed, 0.0) << "the ego reversed";
  EXPECT_LT(crash_x, 140.0) << "the crashed cars were meant to stand";
  EXPECT_GT(obs.ego.x, crash_x + 100.0) << "the ego stayed behind the crash";
}

// Resets `agent` and drives it to the end of the episode, expecting no crash and no R0 frame; returns the
// last observation.
sim::Observation drive_cleanly_to_end(sim::Simulator& simulator, agents::Agent& agent) {
  agent.reset();
  sim::Observation obs;
  int rss_frames = 0;
  while (!simulator.done()) {
    simulator.observe(obs);
    simulator.step(agent.act(obs));
    rss_frames += simulator.frame_metrics().rss_violation ? 1 : 0;
  }
  EXPECT_FALSE(simulator.crashed());
  EXPECT_EQ(rss_frames, 0);
  simulator.observe(obs);
  return obs;
}

// On one lane, at 15 m/s behind a car `ahead` [m] away (centre to centre) that moves at `leader_speed` and
// brakes to a stop (IDM with target speed 0: HighwayEnv's not_zero, it then jitters by +-0.2 m/s): the standstill
// gap, bumper to bumper [m], with the given standoff gaps of GuidanceParams and
// EmergencyParams.
// The ego's gap, bumper to bumper [m], to the first other car once `simulator` has run to its end with an LGL
// agent of parameters `p` (no time budget); the ego must have stopped.
double standstill_gap_to_first(sim::Simulator& simulator, agents::LglAgentParams p) {
  p.reasoning.time_budget = 0.0;
  agents::LglLatticeAgent agent(p);
  const sim::Observation obs = drive_cleanly_to_end(simulator, agent);
  EXPECT_LT(obs.ego.speed, 0.1);
  return obs.others.at(0).x - obs.ego.x - 0.5 * (obs.others.at(0).length + obs.ego.length);
}

double standstill_gap(double ahead, double leader_speed, double standoff, double emergency_gap) {
  sim::VehicleInit leader = vehicle(1, 100.0 + ahead, 0, leader_speed);
  leader.target_speed = 0.0;
  sim::Simulator simulator = highway(20.0, {vehicle(0, 100.0, 0, 15.0, /*is_ego=*/true), leader}, 1);
  agents::LglAgentParams p;
  p.guidance.standoff.gap = standoff;
  p.emergency.standoff.gap = emergency_gap;
  return standstill_gap_to_first(simulator, p);
}

// Whether an ego at a standstill `gap` [m] (bumper to bumper) behind a stopped car on the middle of 3 lanes, the
// others free, pulls out and passes it.
bool pulls_out_from(double gap) {
  sim::Simulator simulator = highway(20.0, {vehicle(0, 100.0, 1, 0.0, /*is_ego=*/true), vehicle(1, 105.0 + gap, 1, 0.0)});
  agents::LglLatticeAgent agent = deterministic_lgl();
  const sim::Observation obs = drive_cleanly_to_end(simulator, agent);
  return obs.ego.x > obs.others.at(0).x + 50.0;
}

// The ego stops with room to pull out around a stopped car later (a lane change from a standstill needs
// 13-16 m, docs/agents.md "Standoff behind stopped cars"); with the standoffs off (HighwayEnv's s0 = 5 m
// bumper to bumper, the RSS distance alone) it stops within a few metres, from where it cannot leave.
TEST(LaneChange, AnEgoStopsWithRoomToPullOutBehindAStoppedCar) {
  const agents::LglAgentParams defaults;
  const double standoff = defaults.guidance.standoff.gap, emergency = defaults.emergency.standoff.gap;
  // closing on a car that stands 80 m ahead
  const double gap = standstill_gap(80.0, 0.0, standoff, emergency);
  EXPECT_GE(gap, 20.0);
  EXPECT_LE(gap, standoff + 5.0);
  const double gap_off = standstill_gap(80.0, 0.0, 0.0, 5.0);
  EXPECT_LT(gap_off, 10.0);
  // following a car at the same speed 40 m ahead that brakes to a stop (6 m/s^2): the standoff only grows
  // below 5 m/s, so less room is kept, but more than the 13 m a pull-out needs
  const double braking = standstill_gap(40.0, 15.0, standoff, emergency);
  EXPECT_GE(braking, 13.0);
  const double braking_off = standstill_gap(40.0, 15.0, 0.0, 5.0);
  EXPECT_LT(braking_off, 10.0);
  // the figures docs/agents.md quotes ("Standoff behind stopped cars")
  std::printf("stopped %.1f m behind a stopped car (standoffs off: %.1f m), %.1f m behind a braking one (off: %.1f m)\n",
              gap, gap_off, braking, braking_off);
}

// On one lane, at 15 m/s behind a leader `ahead` [m] away (centre to centre) at 15 m/s, which closes on a car
// stopped `beyond` [m] ahead of it (the end of a queue) and stops behind it: the ego's standstill gap to the
// leader, bumper to bumper [m], with the given EmergencyParams::queue_range.
double queue_gap(double ahead, double beyond, double queue_range) {
  sim::Simulator simulator = highway(30.0, {vehicle(0, 100.0, 0, 15.0, /*is_ego=*/true), vehicle(1, 100.0 + ahead, 0, 15.0),
                                            vehicle(2, 100.0 + ahead + beyond, 0, 0.0)}, 1);
  agents::LglAgentParams p;
  p.emergency.queue_range = queue_range;
  return standstill_gap_to_first(simulator, p);
}

// Following a leader into a queue (density 2.0, seed 105: the ego stopped 11.5 m behind a leader that had joined
// a queue at a crash, and waited 48 s with the next lanes free): the leader counts as stopped as soon as the queue
// is within EmergencyParams::queue_range of it, so the ego stops with room to pull out, and does, from a standstill
// at that gap with the next lanes free. Without the rule it stops within the 13 m that a pull-out needs. Printed:
// the two gaps (17.5 and 8.5 m when written).
TEST(LaneChange, AnEgoFollowingALeaderIntoAQueueStopsWithRoomToPullOut) {
  const double gap = queue_gap(30.0, 60.0, agents::EmergencyParams{}.queue_range);
  const double without = queue_gap(30.0, 60.0, 0.0);
  std::printf("stopped %.1f m behind a leader that joined a queue (queue_range 0: %.1f m)\n", gap, without);
  EXPECT_LT(without, 13.0);
  EXPECT_GE(gap, 15.0);
  EXPECT_TRUE(pulls_out_from(gap)) << "the ego stayed behind the stopped car";
}

// Stopped where AnEgoStopsWithRoomToPullOutBehindAStoppedCar stops (24 m bumper to bumper behind a stopped car),
// with the next lanes free: the ego pulls out and passes.
TEST(LaneChange, AnEgoStoppedAtTheStandoffPullsOutAroundAStoppedCar) {
  EXPECT_TRUE(pulls_out_from(24.0)) << "the ego stayed behind the stopped car";
}

// Ahead of a car within its RSS distance (class -1) Def. 2's window is empty when the ego is faster
// (rss(front = ego, rear = car) = 0), so the step of a scenario past each slower car had no guidance area:
// the ego crawled beside stopped queues or escorted slower cars and moved on fallbacks (a soak's seed 907,
// GuidanceParams::min_class_window, docs/guidance.md). Over eight NDE episodes (seeds 808-815, density 1.0)
// the window must cut the fallback cycles and not cost speed. Printed once: 221 against 738 fallback cycles,
// 28.86 against 27.88 m/s. (One seed alone is chaotic: seed 907, the first regression episode, now drives
// faster without the window; over seeds 800-863 and 900-963 the window gives 19.8 against 72.4 fallbacks
// per episode and 28.93 against 28.39 m/s.)
TEST(LaneChange, TheClassWindowKeepsEgosOnPlansPastSlowerCars) {
  auto run = [](double min_class_window) {
    double speed = 0.0;
    long fallbacks = 0;
    for (std::uint64_t seed = 808; seed <= 815; ++seed) {
      agents::LglAgentParams p;
      p.reasoning.time_budget = 0.0;
      p.guidance.min_class_window = min_class_window;
      agents::LglLatticeAgent agent(p);
      sim::Simulator simulator(agents::paper_sim_config(1.0, seed));
      const agents::EpisodeResult r = agents::run_episode(simulator, agent, seed, {});
      EXPECT_FALSE(r.metrics.crashed) << seed;
      EXPECT_EQ(r.metrics.rss_violation_frames, 0) << seed;
      speed += r.metrics.mean_speed / 8.0;
      fallbacks += agent.counters().fallback_cycles;
    }
    return std::pair{speed, fallbacks};
  };
  const auto [speed, fallbacks] = run(agents::LglAgentParams{}.guidance.min_class_window);
  const auto [speed_def2, fallbacks_def2] = run(0.0);
  EXPECT_LT(5 * fallbacks, 2 * fallbacks_def2) << fallbacks << " vs " << fallbacks_def2;  // 2.5x fewer
  EXPECT_GT(speed, speed_def2 + 0.5) << speed << " vs " << speed_def2;
}

// Stopped 1 m (bumper to bumper) behind a (nearly) stopped car: the R0 shield brakes at 5 m/s^2 (its margin
// is below 1 m), which at a standstill would back the ego up; the command never asks for that.
TEST(LaneChange, AStoppedEgoCloseBehindAStoppedCarDoesNotReverse) {
  // IDM with target speed 0 (HighwayEnv's not_zero: it jitters by +-0.2 m/s)
  sim::Simulator simulator = highway(5.0, {vehicle(0, 100.0, 1, 0.0, /*is_ego=*/true), vehicle(1, 106.0, 1, 0.0)});
  agents::LglLatticeAgent agent = deterministic_lgl();
  agent.reset();
  sim::Observation obs;
  double min_speed = 0.0;
  while (!simulator.done()) {
    simulator.observe(obs);
    const sim::EgoCommand command = agent.act(obs);
    EXPECT_GE(obs.ego.speed + command.acceleration / simulator.config().policy_frequency, -1e-9) << "t = " << obs.time;
    simulator.step(command);
    simulator.observe(obs);
    min_speed = std::min(min_speed, obs.ego.speed);
  }
  EXPECT_GE(min_speed, -1e-9);
  EXPECT_FALSE(simulator.crashed());
  // the shield's braking is bounded by the standstill, so it is not counted as braking here
  EXPECT_EQ(agent.counters().shield_cycles, 0);
}

namespace {
// One episode at density 2.0 (outside the paper's densities) of LGL+Lattice with `p` and no time budget (the same
// on every machine): the metrics and the agent's counters.
std::pair<sim::EpisodeMetrics, agents::AgentCounters> dense_episode(std::uint64_t seed, agents::LglAgentParams p) {
  p.reasoning.time_budget = 0.0;
  agents::LglLatticeAgent agent(p);
  sim::Simulator simulator(agents::paper_sim_config(2.0, seed));
  const auto result = agents::run_episode(simulator, agent, seed, {});
  return {result.metrics, agent.counters()};
}
}  // namespace

// A soak's crash at density 2.0 (seed 65, outside the paper's densities): a pile-up blocks lanes 0 and 1,
// the ego falls back to the emergency IDM behind the queue on lane 0, and IDM, keeping the standoff behind the
// slow last car of the queue, brakes at up to -10 m/s^2 with a follower inside its RSS distance behind the ego:
// rear-ended at t = 13 s. With braking capped at a_brake_min while the RSS distance ahead holds
// (agents::rss_capped_braking) the ego stops behind the queue without a collision and without an R0 frame. The
// queue rule of the emergency IDM (EmergencyParams::queue_range, session 18) brakes earlier and avoids that
// collision too, so that scene is the one before it (queue_range 0); with the defaults, seed 445 is the one of
// seeds 1-600 that crashes without the cap (a scratch search of session 18).
TEST(LaneChange, AnEgoBrakingForAQueueIsNotRearEndedAtDensityTwo) {
  auto run = [](std::uint64_t seed, bool cap, double queue_range) {
    agents::LglAgentParams p;
    p.rss_brake_cap = cap;
    p.emergency.queue_range = queue_range;
    return dense_episode(seed, p).first;
  };
  const double defaults = agents::EmergencyParams{}.queue_range;
  for (const double queue_range : {0.0, defaults}) {
    const auto capped = run(65, true, queue_range);
    EXPECT_FALSE(capped.crashed) << queue_range;
    EXPECT_EQ(capped.rss_violation_frames, 0) << queue_range;
  }
  EXPECT_FALSE(run(445, true, defaults).crashed);  // (7 R0 frames when written: not the cap's subject)
  EXPECT_TRUE(run(65, false, 0.0).crashed) << "the scene no longer reproduces the rear-end collision it guards against";
  EXPECT_TRUE(run(445, false, defaults).crashed) << "the scene no longer reproduces the rear-end collision it guards against";
}

// When no goal-reaching next snapshot admits a trajectory, the agent tries the safe next snapshots on another lane
// before falling back (LglAgentParams::rescue_with_successors). Seed 154 at density 2.0: the goal-reaching
// candidates run into slow and stopped traffic; printed once: without the rescue 110 fallback cycles and 26.54
// m/s, with it 4 and 28.95 m/s, the same R0 frames (none).
TEST(LaneChange, AnEgoWhoseGoalCandidatesAllFailChangesLane) {
  auto run = [](bool rescue, std::uint64_t seed = 154) {
    agents::LglAgentParams p;
    p.rescue_with_successors = rescue;
    return dense_episode(seed, p);
  };
  const auto [rescued, rescued_counters] = run(true);
  const auto [plain, plain_counters] = run(false);
  EXPECT_FALSE(rescued.crashed);
  EXPECT_EQ(rescued.rss_violation_frames, 0);
  EXPECT_EQ(plain.rss_violation_frames, 0);
  EXPECT_GT(rescued_counters.rescued_cycles, 0);
  EXPECT_EQ(plain_counters.rescued_cycles, 0);
  EXPECT_LT(4 * rescued_counters.fallback_cycles, plain_counters.fallback_cycles)
      << rescued_counters.fallback_cycles << " vs " << plain_counters.fallback_cycles;
  EXPECT_GT(rescued.mean_speed, plain.mean_speed + 1.0) << rescued.mean_speed << " vs " << plain.mean_speed;
  // Only other lanes: a rescue that also took the ego's own lane planned, in seed 35's first cycles, a lane-keeping
  // trajectory instead of the emergency IDM's braking behind a car spawned near the RSS distance (4 R0 frames).
  EXPECT_EQ(run(true, 35).first.rss_violation_frames, 0);
}

// The lattice checks its cheapest collision-free candidates for R0 on the way (RssFrontValidator) and returns
// the first that keeps it; if none of the rss_candidates cheapest does, the cycle falls back. One NDE episode
// (density 1.0, seed 2, the one of seeds 1-10 with the most rejections): with the check on, candidates are
// rejected, and the R0 shield has less to brake for than with the check off (then nothing is rejected); with
// every candidate checked, fewer cycles fall back for want of a trajectory. No R0 frame in any.
TEST(LaneChange, TheLatticeReturnsItsCheapestCandidateThatKeepsR0OnTheWay) {
  struct Run {
    long rejected, no_trajectory, shield, r0_frames;
  };
  auto run = [](bool check, int candidates) {
    agents::LglAgentParams p;
    p.reasoning.time_budget = 0.0;
    p.check_rss_on_the_way = check;
    p.rss_candidates = candidates;
    agents::LglLatticeAgent agent(p);
    sim::Simulator simulator(agents::paper_sim_config(1.0, 2));
    const agents::EpisodeResult r = agents::run_episode(simulator, agent, 2, {});
    EXPECT_FALSE(r.metrics.crashed);
    return Run{agent.counters().rss_rejected_plans,
               agent.counters().fallbacks[static_cast<int>(agents::FallbackReason::kNoTrajectory)],
               agent.counters().shield_cycles, r.metrics.rss_violation_frames};
  };
  const Run on = run(true, agents::LglAgentParams{}.rss_candidates), off = run(false, 7), all = run(true, 1 << 30);
  std::printf("rejected %ld / %ld / %ld, no_trajectory %ld / %ld / %ld, shield %ld / %ld / %ld, R0 frames %ld / %ld / %ld"
              " (default / off / all)\n", on.rejected, off.rejected, all.rejected, on.no_trajectory, off.no_trajectory,
              all.no_trajectory, on.shield, off.shield, all.shield, on.r0_frames, off.r0_frames, all.r0_frames);
  EXPECT_GT(on.rejected, 0);
  EXPECT_EQ(off.rejected, 0);
  EXPECT_LT(on.shield, off.shield);
  EXPECT_LT(all.no_trajectory, on.no_trajectory);
  EXPECT_EQ(on.r0_frames, 0);
  EXPECT_EQ(off.r0_frames, 0);
  EXPECT_EQ(all.r0_frames, 0);
}

// U_cons as the agent computes it (review 29: no test covered the wiring): on every cycle that reasoned and
// planned, the chosen candidate's U_cons is mu(its area ∩ the area of the last planned cycle), 0 on an episode's
// first plan, also after reset(). Recomputed here with guidance::measure from the areas the agent reports.
TEST(LaneChange, UConsIsTheMeasureAgainstTheLastPlannedArea) {
  agents::LglAgentParams p;
  p.reasoning.time_budget = 0.0;
  p.reasoning.w3 = 1e-3;  // so that U_cons also ranks (docs/guidance.md: about 1e-3 competes with one step)
  agents::LglLatticeAgent agent(p);
  for (int episode = 0; episode < 2; ++episode) {  // the second after the runner's reset()
    std::optional<guidance::GuidanceArea> last_planned;
    int checked = 0, positive = 0;
    bool first = true;
    sim::Simulator simulator(agents::paper_sim_config(1.0, 3));
    (void)agents::run_episode(simulator, agent, 3, [&](const sim::Simulator&, const sim::Observation&,
                                                        const agents::Agent& a) {
      const agents::StepInfo& step = a.last_step();
      const bool planned = !step.fallback && step.area != nullptr;
      if (step.reasoned && planned) {
        const double expected = last_planned ? guidance::measure(*step.area, *last_planned) : 0.0;
        EXPECT_EQ(agent.last_consistency(), expected) << "episode " << episode << ", check " << checked;
        if (first) EXPECT_EQ(agent.last_consistency(), 0.0);
        ++checked;
        positive += expected > 0.0;
        first = false;
      }
      if (planned) last_planned = *step.area;
    });
    EXPECT_GT(checked, 5) << episode;
    EXPECT_GT(positive, 2) << episode;
  }
}
