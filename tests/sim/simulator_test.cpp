// Simulator behaviour: spawning statistics, determinism, metrics definitions, NDE calibration.
#include <gtest/gtest.h>

#include <cstdio>

#include <cmath>
#include <vector>

#include "lgl/sim/calibration.hpp"
#include "lgl/sim/controllers.hpp"
#include "lgl/sim/simulator.hpp"

namespace {

using namespace lgl::sim;

TEST(SimSpawn, CreateRandomStatisticsOverManySeeds) {
  // highway_env.md 3.3: ego x0 = 3 offset + offset U(0.9, 1.1), offset = 2 * 37 * exp(-0.5);
  // others each 0.9..1.1 x (12 + v) exp(-0.5) beyond the furthest so far, v ~ U(21, 24), random lane.
  Simulator sim;
  const double f = std::exp(-0.5);
  const double ego_off = 2.0 * 37.0 * f;
  std::vector<int> lane_count(4, 0);
  double gap_sum = 0, speed_sum = 0, last_x_sum = 0;
  int gaps = 0;
  const int seeds = 200;
  for (int seed = 0; seed < seeds; ++seed) {
    sim.reset(static_cast<std::uint64_t>(seed));
    const Observation o = sim.observe();
    ASSERT_EQ(o.others.size(), 50u);
    EXPECT_GE(o.ego.x, 3.9 * ego_off - 1e-9);
    EXPECT_LE(o.ego.x, 4.1 * ego_off + 1e-9);
    EXPECT_EQ(o.ego.speed, 25.0);
    EXPECT_EQ(o.ego.y, o.ego.lane * 4.0);
    double prev = o.ego.x;
    for (const VehicleState& u : o.others) {
      EXPECT_GE(u.speed, 21.0);
      EXPECT_LE(u.speed, 24.0);
      const double off = (12.0 + u.speed) * f;
      EXPECT_GE(u.x - prev, 0.9 * off - 1e-9);  // all spawn ahead, in increasing x
      EXPECT_LE(u.x - prev, 1.1 * off + 1e-9);
      EXPECT_EQ(u.y, u.lane * 4.0);
      EXPECT_EQ(u.heading, 0.0);
      ++lane_count[static_cast<std::size_t>(u.lane)];
      gap_sum += u.x - prev;
      speed_sum += u.speed;
      ++gaps;
      prev = u.x;
    }
    ++lane_count[static_cast<std::size_t>(o.ego.lane)];
    last_x_sum += o.others.back().x;
  }
  const int total = seeds * 51;
  for (int l = 0; l < 4; ++l) EXPECT_NEAR(lane_count[static_cast<std::size_t>(l)] / double(total), 0.25, 0.02);
  EXPECT_NEAR(speed_sum / gaps, 22.5, 0.05);
  EXPECT_NEAR(gap_sum / gaps, (12.0 + 22.5) * f, 0.05);          // 20.93 m
  EXPECT_NEAR(last_x_sum / seeds, 4.0 * ego_off + 50 * 34.5 * f, 3.0);  // ~1226 m
}

TEST(SimSpawn, DensityScalesGaps) {
  SimConfig cfg;
  cfg.density = 0.5;
  Simulator sim(cfg);
  sim.reset(7);
  const Observation o = sim.observe();
  double prev = o.ego.x;
  for (const VehicleState& u : o.others) {
    EXPECT_GE(u.x - prev, 2.0 * 0.9 * (12.0 + u.speed) * std::exp(-0.5) - 1e-9);
    prev = u.x;
  }
}

std::vector<double> run_trace(SimConfig cfg, std::uint64_t seed, int policy_steps) {
  Simulator sim(cfg);
  sim.reset(seed);
  std::vector<double> out;
  Observation o;
  for (int k = 0; k < policy_steps && !sim.done(); ++k) {
    sim.observe(o);
    sim.step(k % 3 == 0 ? EgoCommand::meta_action(MetaAction::LaneRight) : idm_lane_keeping_command(o));
    sim.observe(o);
    for (const VehicleState& u : o.others) {
      out.push_back(u.x);
      out.push_back(u.y);
      out.push_back(u.speed);
    }
    out.push_back(o.ego.x);
  }
  return out;
}

TEST(SimDeterminism, SameSeedSameEpisodeBitForBit) {
  for (TrafficModel m : {TrafficModel::Idm, TrafficModel::Nde}) {
    SimConfig cfg;
    cfg.traffic = m;
    const auto a = run_trace(cfg, 42, 20);
    const auto b = run_trace(cfg, 42, 20);
    ASSERT_FALSE(a.empty());
    EXPECT_EQ(a, b);  // exact equality of every double
    EXPECT_NE(a, run_trace(cfg, 43, 20));
  }
  // reset() on the same object reproduces the episode too.
  SimConfig cfg;
  cfg.traffic = TrafficModel::Nde;
  Simulator sim(cfg);
  sim.reset(5);
  for (int k = 0; k < 10; ++k) sim.step(EgoCommand::meta_action(MetaAction::Idle));
  const Observation first = sim.observe();
  sim.reset(5);
  for (int k = 0; k < 10; ++k) sim.step(EgoCommand::meta_action(MetaAction::Idle));
  const Observation second = sim.observe();
  for (std::size_t i = 0; i < first.others.size(); ++i) EXPECT_EQ(first.others[i].x, second.others[i].x);
}

TEST(SimEpisode, DurationAndPolicyFrequency) {
  SimConfig cfg;
  cfg.vehicles_count = 0;
  cfg.duration = 40;
  cfg.policy_frequency = 1;
  Simulator sim(cfg);
  EXPECT_EQ(sim.frames_per_step(), 15);
  EXPECT_NEAR(sim.observe().command_period, 1.0, 1e-12);  // a command is held for 15 frames of 1/15 s
  SimConfig uneven = cfg;
  uneven.policy_frequency = 4.0;  // 15 / 4 frames: a command is held for 3 frames (0.2 s), not 0.25 s
  Simulator four_hz(uneven);
  EXPECT_EQ(four_hz.frames_per_step(), 3);
  EXPECT_NEAR(four_hz.observe().command_period, 0.2, 1e-12);
  int steps = 0;
  while (!sim.done()) {
    sim.step(EgoCommand::meta_action(MetaAction::Idle));
    ++steps;
  }
  EXPECT_EQ(steps, 40);
  EXPECT_EQ(sim.frame(), 600);
  EXPECT_TRUE(sim.truncated());
  EXPECT_FALSE(sim.crashed());
  EXPECT_TRUE(sim.metrics().success);
  EXPECT_EQ(sim.metrics().frames, 600);
  EXPECT_NEAR(sim.metrics().mean_speed, 25.0, 1e-9);
  EXPECT_NEAR(sim.metrics().distance, 25.0 * 40, 1e-6);
  EXPECT_TRUE(std::isinf(sim.metrics().min_ttc_front));
  // Reward of the final state: alive, speed 25 -> high_speed 0.5, lane k -> 0.1 k/3.
  const double expected = (0.1 * sim.observe().ego.lane / 3.0 + 0.4 * 0.5 + 1.0) / 1.5;
  EXPECT_NEAR(sim.reward(), expected, 1e-12);
}

// Past the road's end no car sees the others (HighwayEnv), so on HighwayEnv's 10 km road the followers
// drove into an ego that passed it: a 600 s episode at ~30 m/s. The default road is long enough for the
// duration; an explicit road_length is kept.
TEST(SimRoad, ARoadLongEnoughForTheDuration) {
  SimConfig cfg;
  cfg.vehicles_count = 20;
  cfg.duration = 600;
  cfg.traffic = TrafficModel::Nde;
  const auto drive = [](const SimConfig& c, double& ego_x) {
    Simulator sim(c);
    sim.reset(0);
    Observation obs;
    while (!sim.done()) {
      sim.observe(obs);
      sim.step(idm_lane_keeping_command(obs));
    }
    sim.observe(obs);
    ego_x = obs.ego.x;
    return sim;
  };
  double ego_x = 0.0;
  const Simulator long_road = drive(cfg, ego_x);
  EXPECT_GT(ego_x, 12000.0);
  EXPECT_FALSE(long_road.crashed()) << "at x = " << ego_x;
  EXPECT_GE(long_road.observe().road.length, 1000.0 + 40.0 * 600);
  SimConfig short_road = cfg;
  short_road.road_length = 10000.0;
  const Simulator highway_env = drive(short_road, ego_x);
  EXPECT_EQ(highway_env.observe().road.length, 10000.0);
  EXPECT_TRUE(highway_env.crashed()) << "the followers no longer saw the ego past 10 km";
  EXPECT_GT(ego_x, 10000.0);
  // a short episode keeps HighwayEnv's road
  EXPECT_EQ(Simulator(SimConfig{}).observe().road.length, 10000.0);
}

TEST(SimMetrics, RssFormula) {
  EXPECT_NEAR(rss_safe_distance(25, 25), 5.05, 1e-9);    // authors_prototype.md 3.2
  EXPECT_NEAR(rss_safe_distance(30, 25), 33.55, 1e-9);
  EXPECT_EQ(rss_safe_distance(10, 30), 0.0);            // clipped at 0
}

// Ego (lane ego_lane, x = 100, v = ve) and one IDM car (lane car_lane, x = car_x, v = vc, target vc).
Simulator two_car(int ego_lane, double ve, int car_lane, double car_x, double vc) {
  InitialState s;
  s.lanes = 4;
  VehicleInit e;
  e.id = 0; e.is_ego = true; e.x = 100; e.y = 4.0 * ego_lane; e.speed = ve;
  VehicleInit c;
  c.id = 1; c.x = car_x; c.y = 4.0 * car_lane; c.speed = vc; c.target_speed = vc; c.timer = 0.0;
  s.vehicles = {e, c};
  SimConfig cfg;
  cfg.policy_frequency = 15;
  Simulator sim(cfg);
  sim.reset(s);
  return sim;
}

TEST(SimMetrics, TimeToCollisionAndRssViolation) {
  // Same lane, leader 30 m ahead (bumper gap 25 m), closing at 5 m/s.
  Simulator sim = two_car(1, 25, 1, 130, 20);
  sim.step(EgoCommand::continuous(0, 0));
  const Observation o = sim.observe();
  const double gap = o.others[0].x - o.ego.x - 5.0;
  const double closing = o.ego.speed - o.others[0].speed;
  EXPECT_NEAR(sim.frame_metrics().gap_front, gap, 1e-12);
  EXPECT_NEAR(sim.frame_metrics().ttc_front, gap / closing, 1e-12);
  EXPECT_NEAR(sim.metrics().min_ttc_front, gap / closing, 1e-12);
  // RSS(25, 20) = 2.5 + 0.025 + 25.5^2/10 - 40 = 27.55 m > 24.67 m gap: violated.
  EXPECT_NEAR(sim.frame_metrics().rss_front, 27.55, 1e-9);
  EXPECT_TRUE(sim.frame_metrics().rss_violation);
  EXPECT_EQ(sim.metrics().rss_violation_frames, 1);
  EXPECT_TRUE(std::isinf(sim.frame_metrics().ttc_rear));
  // Opening gap (leader faster): no finite TTC.
  Simulator open = two_car(1, 20, 1, 130, 25);
  open.step(EgoCommand::continuous(0, 0));
  EXPECT_TRUE(std::isinf(open.frame_metrics().ttc_front));
  EXPECT_FALSE(open.frame_metrics().rss_violation);
  // Follower closing from behind.
  Simulator rear = two_car(1, 20, 1, 70, 25);
  rear.step(EgoCommand::continuous(0, 0));
  const Observation r = rear.observe();
  EXPECT_NEAR(rear.frame_metrics().ttc_rear, (r.ego.x - r.others[0].x - 5.0) / (r.others[0].speed - r.ego.speed), 1e-12);
}

TEST(SimMetrics, OvertakesOnTheLeftAndRight) {
  // Ego in lane 0 at 30 m/s passes a 20 m/s car in lane 1: overtaking on the left.
  Simulator left = two_car(0, 30, 1, 120, 20);
  while (left.time() < 5) left.step(EgoCommand::continuous(0, 0));
  EXPECT_EQ(left.metrics().overtakes_left, 1);
  EXPECT_EQ(left.metrics().overtakes_right, 0);
  EXPECT_GT(left.observe().ego.x, left.observe().others[0].x);
  // Ego in lane 2 passes a car in lane 1: overtaking on the right.
  Simulator right = two_car(2, 30, 1, 120, 20);
  while (right.time() < 5) right.step(EgoCommand::continuous(0, 0));
  EXPECT_EQ(right.metrics().overtakes_right, 1);
  EXPECT_EQ(right.metrics().overtakes_left, 0);
  EXPECT_EQ(right.metrics().lane_changes, 0);
  EXPECT_NEAR(right.metrics().lane_time_share[2], 1.0, 0);
}

// Pf1's / Pf2's pattern: a car the ego followed on its lane, then passed from the next lane on its right / left.
// Passing a car the ego never followed, or from two lanes over, is an overtake but not a pull-out.
TEST(SimMetrics, PullOutOvertakesAreCarsFollowedOnTheirLaneThenPassedFromTheNextLane) {
  auto drive = [](int car_lane, std::vector<MetaAction> lane_changes) {
    Simulator sim = two_car(1, 30, car_lane, 150, 20);  // the car 50 m ahead, 10 m/s slower
    for (MetaAction a : lane_changes) sim.step(EgoCommand::meta_action(a));
    while (sim.time() < 8) sim.step(EgoCommand::meta_action(MetaAction::Idle));
    EXPECT_FALSE(sim.metrics().crashed);
    EXPECT_GT(sim.observe().ego.x, sim.observe().others[0].x);
    return sim.metrics();
  };
  const EpisodeMetrics right = drive(1, {MetaAction::LaneRight});  // followed on lane 1, passed from lane 2
  EXPECT_EQ(right.overtakes_right, 1);
  EXPECT_EQ(right.pull_out_overtakes_right, 1);
  EXPECT_EQ(right.pull_out_overtakes_left, 0);
  const EpisodeMetrics left = drive(1, {MetaAction::LaneLeft});  // passed from lane 0
  EXPECT_EQ(left.overtakes_left, 1);
  EXPECT_EQ(left.pull_out_overtakes_left, 1);
  EXPECT_EQ(left.pull_out_overtakes_right, 0);
  const EpisodeMetrics never_followed = drive(2, {});  // the car on lane 2, the ego stays on lane 1
  EXPECT_EQ(never_followed.overtakes_left, 1);
  EXPECT_EQ(never_followed.pull_out_overtakes_left, 0);
  const EpisodeMetrics two_over = drive(1, {MetaAction::LaneRight, MetaAction::LaneRight});  // passed from lane 3
  EXPECT_EQ(two_over.overtakes_right, 1);
  EXPECT_EQ(two_over.pull_out_overtakes_right, 0);
  // Only the leader is followed (review 31: any car ahead on the lane counted): two cars ahead on lane 1, the ego
  // pulls out right and passes both; the second was never its leader.
  InitialState s;
  s.lanes = 4;
  VehicleInit e;
  e.id = 0; e.is_ego = true; e.x = 100; e.y = 4.0; e.speed = 30;
  VehicleInit lead, far;
  lead.id = 1; lead.x = 150; lead.y = 4.0; lead.speed = lead.target_speed = 20; lead.timer = 0.0;
  // 200 m ahead of the leader and faster: too far for MOBIL to move the leader to another lane
  far.id = 2; far.x = 350; far.y = 4.0; far.speed = far.target_speed = 22; far.timer = 0.0;
  s.vehicles = {e, lead, far};
  SimConfig cfg;
  cfg.policy_frequency = 15;
  Simulator sim(cfg);
  sim.reset(s);
  sim.step(EgoCommand::meta_action(MetaAction::LaneRight));
  while (sim.time() < 35) sim.step(EgoCommand::meta_action(MetaAction::Idle));
  ASSERT_FALSE(sim.metrics().crashed);
  for (const VehicleState& o : sim.observe().others) ASSERT_EQ(o.lane, 1) << "car " << o.id << " changed lanes";
  EXPECT_EQ(sim.metrics().overtakes_right, 2);
  EXPECT_EQ(sim.metrics().pull_out_overtakes_right, 1);
}

TEST(SimMetrics, LaneChangesAndLaneShare) {
  Simulator sim = two_car(1, 25, 3, 1000, 25);
  sim.step(EgoCommand::meta_action(MetaAction::LaneRight));
  for (int k = 0; k < 44; ++k) sim.step(EgoCommand::meta_action(MetaAction::Idle));  // 3 s total
  const EpisodeMetrics& m = sim.metrics();
  EXPECT_EQ(m.lane_changes, 1);
  EXPECT_EQ(m.lane_changes_right, 1);  // lane 1 -> 2: to the right (lane 0 is the leftmost)
  EXPECT_EQ(m.lane_changes_left, 0);
  EXPECT_EQ(sim.observe().ego.lane, 2);
  const double sum = m.lane_time_share[0] + m.lane_time_share[1] + m.lane_time_share[2] + m.lane_time_share[3];
  EXPECT_NEAR(sum, 1.0, 1e-12);
  EXPECT_GE(m.lane_time_share[1], 5.0 / 45.0 - 1e-12);  // lane 2 reached between frames 6 and 8 (run table)
  EXPECT_LE(m.lane_time_share[1], 7.0 / 45.0 + 1e-12);
  // and back to the left
  sim.step(EgoCommand::meta_action(MetaAction::LaneLeft));
  for (int k = 0; k < 44; ++k) sim.step(EgoCommand::meta_action(MetaAction::Idle));
  EXPECT_EQ(sim.observe().ego.lane, 1);
  EXPECT_EQ(m.lane_changes, 2);
  EXPECT_EQ(m.lane_changes_left, 1);
  EXPECT_EQ(m.lane_changes_right, 1);
}

// highway_env.md §10: _simulate runs all int(f_sim // f_pol) frames of a policy step, with no termination
// check inside, and the reward is scored on the state after the last one; §7.2: the crashed ego gets
// steering 0 and acceleration -v, so v <- v (1 - dt) per frame. Review 25, probe (a).
InitialState crash_within_a_step() {
  InitialState s;
  VehicleInit e;  // meta ego at its target speed 25 m/s in lane 1
  e.id = 0; e.is_ego = true; e.x = 100; e.y = 4; e.speed = 25;
  VehicleInit l;  // slow IDM car 18 m ahead: the ego hits it on frame 10 of the first 1 Hz step
  l.id = 1; l.x = 118; l.y = 4; l.speed = 5; l.target_speed = 5; l.timer = 0.5;
  s.vehicles = {e, l};
  return s;
}

TEST(SimEpisode, CrashInsideAPolicyStepStillRunsEveryFrame) {
  SimConfig cfg;
  cfg.policy_frequency = 1.0;  // the DQN's rate: 15 frames per step
  Simulator sim(cfg);
  sim.reset(crash_within_a_step());
  sim.step(EgoCommand::meta_action(MetaAction::Idle));
  ASSERT_TRUE(sim.crashed());
  EXPECT_EQ(sim.frame(), 15);  // not 10: the step is finished
  // Frames 1..10 at 25 m/s exactly (IDLE at the target speed: a = KP_A (25 - 25) = 0); crashed on frame
  // 10, then 5 frames of v <- v (1 - 1/15): 25 (14/15)^5 = 17.706139917695 m/s.
  EXPECT_EQ(sim.metrics().frames, 10);  // the metrics end with the crash frame
  EXPECT_NEAR(sim.observe().ego.speed, 25.0 * std::pow(14.0 / 15.0, 5), 1e-9);
  // Reward after frame 15: (-1 crashed + 0.1 * target lane 1/3 + 0.4 * clip((17.7 - 20)/10) = 0, + 1) / 1.5
  // = (0.1/3) / 1.5 = 1/45 = 0.022222 (stopping at frame 10 gave 0.155556: high_speed 0.5 at 25 m/s).
  EXPECT_NEAR(sim.reward(), 1.0 / 45.0, 1e-12);
  EXPECT_TRUE(sim.done());
  const double x = sim.observe().ego.x;
  sim.step(EgoCommand::meta_action(MetaAction::Idle));  // stepping after done() is a no-op
  sim.step_frame(nullptr);                               // also frame by frame, at a step boundary
  EXPECT_EQ(sim.frame(), 15);
  EXPECT_EQ(sim.observe().ego.x, x);

  // Frame by frame (as cmd_sim and agents driving frames do): 15 calls from a boundary are one step(),
  // bit for bit, although done() is already true after the 10th.
  Simulator frames(cfg);
  frames.reset(crash_within_a_step());
  const EgoCommand idle = EgoCommand::meta_action(MetaAction::Idle);
  for (int k = 0; k < 15; ++k) frames.step_frame(k == 0 ? &idle : nullptr);
  EXPECT_EQ(frames.frame(), 15);
  const Observation a = sim.observe(), b = frames.observe();
  EXPECT_EQ(a.ego.x, b.ego.x);
  EXPECT_EQ(a.ego.speed, b.ego.speed);
  EXPECT_EQ(a.others[0].x, b.others[0].x);
  EXPECT_EQ(sim.reward(), frames.reward());
}

TEST(SimEpisode, TruncationCountsPolicyTimeAsHighwayEnv) {
  // highway_env.md §10: time += 1/f_pol (float) per step before simulating, truncated when time >= duration,
  // after a whole step of int(15 // f_pol) frames. Decisions = least n with the float sum of n x 1/f_pol
  // reaching the duration (checked with python3):
  struct Case {
    double policy_frequency, duration;
    int decisions, frames;
  };
  const Case cases[] = {
      {15.0, 60.0, 900, 900},  // paper: 900 x (1/15) = 60.0000000000013 >= 60 (899: 59.93); 1 frame per step
      {1.0, 60.0, 60, 900},    // the DQN's 1 Hz: 1.0 exact, 60 x 15 frames
      {15.0, 40.0, 600, 600},  // 600 x (1/15) = 40.0000000000003
      {1.0, 40.0, 40, 600},    // highway-v0
      {2.0, 40.0, 80, 560},    // 0.5 exact: 80 steps x (15 // 2 = 7) frames (frame count gave 86 / 600)
      {4.0, 40.0, 160, 480},   // 0.25 exact: 160 x 3 (gave 200 / 600)
      {7.5, 40.0, 301, 602},   // 300 x 0.13333 = 39.9999999999999 < 40: 301 x 2 (gave 300 / 600)
      {0.1, 40.0, 4, 596},     // 10 s steps of 15 // 0.1 = 149 frames
      {1.0, 40.5, 41, 615},    // not a whole number of periods: the last step is still whole
  };
  for (const Case& c : cases) {
    SimConfig cfg;
    cfg.vehicles_count = 0;
    cfg.policy_frequency = c.policy_frequency;
    cfg.duration = c.duration;
    Simulator sim(cfg);
    int decisions = 0;
    while (!sim.done()) {
      sim.step(EgoCommand::meta_action(MetaAction::Idle));
      ++decisions;
    }
    SCOPED_TRACE(testing::Message() << c.policy_frequency << " Hz, " << c.duration << " s");
    EXPECT_EQ(decisions, c.decisions);
    EXPECT_EQ(sim.frame(), c.frames);
    EXPECT_EQ(sim.frame(), c.decisions * sim.frames_per_step());
    EXPECT_TRUE(sim.truncated());
    EXPECT_TRUE(sim.metrics().success);
    EXPECT_EQ(sim.metrics().frames, c.frames);
    EXPECT_GE(sim.policy_time(), c.duration);
    // Driving frame by frame ends on the same frame: never in the middle of a step.
    Simulator frames(cfg);
    const EgoCommand idle = EgoCommand::meta_action(MetaAction::Idle);
    while (!frames.done()) frames.step_frame(frames.frame() % frames.frames_per_step() == 0 ? &idle : nullptr);
    EXPECT_EQ(frames.frame(), c.frames);
  }
}

TEST(SimEpisode, TimeIsSimulatedTimePolicyTimeIsHighwayEnvs) {
  // 4 Hz with 15 Hz frames: a decision holds 15 // 4 = 3 frames = 0.2 s of simulation, while HighwayEnv's
  // env.time advances 0.25 s per decision (at the step's start).
  SimConfig cfg;
  cfg.vehicles_count = 0;
  cfg.policy_frequency = 4.0;
  Simulator sim(cfg);
  sim.step(EgoCommand::meta_action(MetaAction::Idle));
  EXPECT_NEAR(sim.time(), 0.2, 1e-12);
  EXPECT_NEAR(sim.observe().time, 0.2, 1e-12);
  EXPECT_EQ(sim.policy_time(), 0.25);
  sim.step_frame(nullptr);  // first frame of the next step: env.time is already 0.5
  EXPECT_EQ(sim.policy_time(), 0.5);
  EXPECT_FALSE(sim.truncated());
  // 15 // 0.1 = 149 frames per step (Python's float //), not floor(15 / 0.1) = 150.
  cfg.policy_frequency = 0.1;
  EXPECT_EQ(Simulator(cfg).frames_per_step(), 149);
}

TEST(SimMetrics, Sandwiched) {
  // Leader 20 m and follower 20 m away (bumper gaps 15 m < 1 s x 25 m/s): sandwiched.
  InitialState s;
  VehicleInit e;
  e.id = 0; e.is_ego = true; e.x = 100; e.y = 4; e.speed = 25;
  VehicleInit a;
  a.id = 1; a.x = 120; a.y = 4; a.speed = 25; a.timer = 0;
  VehicleInit b = a;
  b.id = 2; b.x = 80;
  s.vehicles = {e, a, b};
  Simulator sim;
  sim.reset(s);
  sim.step_frame(nullptr);
  EXPECT_TRUE(sim.frame_metrics().sandwiched);
  EXPECT_EQ(sim.metrics().sandwiched_frames, 1);
  // Follower 60 m behind: not close.
  s.vehicles[2].x = 40;
  sim.reset(s);
  sim.step_frame(nullptr);
  EXPECT_FALSE(sim.frame_metrics().sandwiched);
}

TEST(SimObservation, IsACompleteSnapshot) {
  Simulator sim;
  sim.reset(3);
  sim.step(EgoCommand::continuous(1.0, 0.0));
  const Observation o = sim.observe();
  EXPECT_EQ(o.road.lanes, 4);
  EXPECT_EQ(o.road.lane_width, 4.0);
  EXPECT_EQ(o.road.speed_limit, 30.0);
  EXPECT_EQ(o.ego.id, 0);
  EXPECT_EQ(o.others.size(), 50u);
  EXPECT_NEAR(o.time, 1.0, 1e-12);
  EXPECT_EQ(o.ego_acceleration, 1.0);
  EXPECT_NEAR(o.ego.speed, 26.0, 1e-9);
  for (std::size_t i = 0; i < o.others.size(); ++i) EXPECT_EQ(o.others[i].id, static_cast<int>(i) + 1);
  EXPECT_EQ(o.road.lane_at(2.0), 0);  // boundary tie -> lower index
  EXPECT_EQ(o.road.lane_at(2.0001), 1);
}

TEST(SimNde, CalibratedToPublicStatistics) {
  SimConfig cfg;
  cfg.traffic = TrafficModel::Nde;
  cfg.duration = 60;
  // Deterministic (seeded), so the bounds are not a flakiness margin; all but the speed s.d. also hold on
  // the 8-episode sets from seeds 0 and 5000 (measured over the three: mean 29.90-30.49, s.d. 3.01-4.23,
  // quartiles 0.82-0.84 / 1.13-1.22 / 1.74-1.93 s, LC 0.094-0.109 per veh-km, acceleration s.d.
  // 0.307-0.326 m/s^2 and lag-1 correlation 0.934-0.941), while each of these fails on seed 1000 (review
  // 25, section 6; only comfort_brake 2, lc_max_braking 4, lc_min_speed 0, lc_leader_range inf pass): noise off
  // (acceleration s.d. 0.17), noise x2 (0.56), noise_tau 0.1 (correlation 0.61), lc_prob_max x2 (LC 0.159)
  // or x0.4 (0.056), jam_gap 5 (p25 0.94), headway_median 0.65 (p25 0.91), v0_mean 35.3 (mean 30.61),
  // acc_max 3 (LC 0.131), lc_politeness 0.5 (LC 0.122).
  const TrafficStats s = measure_traffic(cfg, 8, 1000);
  const TrafficTargets t;
  EXPECT_NEAR(s.speed_mean, t.speed_mean, 0.5);
  EXPECT_NEAR(s.speed_sd, t.speed_sd, 0.6);  // driver draws: 8 episodes spread 3.0-4.2 m/s
  EXPECT_NEAR(s.headway_p25, t.headway_p25, 0.06);
  EXPECT_NEAR(s.headway_p50, t.headway_p50, 0.1);
  EXPECT_NEAR(s.headway_p75, t.headway_p75, 0.2);
  // the published range itself: NDE's 0.066 to highD's 0.12 per veh-km
  EXPECT_GE(s.lc_per_veh_km, t.lc_per_veh_km_lo);
  EXPECT_LE(s.lc_per_veh_km, t.lc_per_veh_km_hi);
  // The executed acceleration is IDM + OU noise; the noise alone has s.d. noise_sd = 0.3 m/s^2 and
  // frame-to-frame correlation exp(-dt / noise_tau) = exp(-1/15) = 0.9355; the smooth IDM part adds little.
  EXPECT_NEAR(s.accel_sd, cfg.nde.noise_sd, 0.05);
  EXPECT_NEAR(s.accel_lag1_corr, std::exp(-1.0 / 15.0 / cfg.nde.noise_tau), 0.02);
  EXPECT_GT(s.accel_samples, 300000);
  EXPECT_LT(s.traffic_crash_share, 0.01);
  EXPECT_EQ(s.ego_crashes, 0);
  // The HighwayEnv IDM traffic is far from these statistics (it is the point of the NDE model).
  SimConfig idm;
  idm.duration = 60;
  const TrafficStats h = measure_traffic(idm, 3, 1000);
  EXPECT_LT(h.speed_mean, 25.0);
}

}  // namespace
