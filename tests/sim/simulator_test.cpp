// Simulator behaviour: spawning statistics, determinism, metrics definitions, NDE calibration.
#include <gtest/gtest.h>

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
  const TrafficStats s = measure_traffic(cfg, 8, 1000);
  const TrafficTargets t;
  EXPECT_NEAR(s.speed_mean, t.speed_mean, 0.75);
  EXPECT_NEAR(s.speed_sd, t.speed_sd, 0.6);
  EXPECT_NEAR(s.headway_p25, t.headway_p25, 0.12);
  EXPECT_NEAR(s.headway_p50, t.headway_p50, 0.15);
  EXPECT_NEAR(s.headway_p75, t.headway_p75, 0.25);
  EXPECT_GE(s.lc_per_veh_km, 0.5 * t.lc_per_veh_km_lo);
  EXPECT_LE(s.lc_per_veh_km, 1.5 * t.lc_per_veh_km_hi);
  EXPECT_LT(s.traffic_crash_share, 0.01);
  EXPECT_EQ(s.ego_crashes, 0);
  // The HighwayEnv IDM traffic is far from these statistics (it is the point of the NDE model).
  SimConfig idm;
  idm.duration = 60;
  const TrafficStats h = measure_traffic(idm, 3, 1000);
  EXPECT_LT(h.speed_mean, 25.0);
}

}  // namespace
