#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "lgl/agents/agent.hpp"
#include "lgl/agents/emergency.hpp"
#include "lgl/agents/idm_mobil_agent.hpp"
#include "lgl/agents/lattice_agent.hpp"
#include "lgl/agents/lgl_agent.hpp"
#include "lgl/agents/perception.hpp"
#include "lgl/agents/rss_check.hpp"
#include "lgl/planning/pure_pursuit.hpp"
#include "lgl/sim/controllers.hpp"
#include "lgl/sim/dynamics.hpp"

using namespace lgl;

namespace {
sim::Observation road_with(double ego_x, double ego_v, std::vector<sim::VehicleState> others) {
  sim::Observation obs;
  obs.ego.id = 0;
  obs.ego.x = ego_x;
  obs.ego.y = 4.0;
  obs.ego.lane = 1;
  obs.ego.speed = ego_v;
  obs.others = std::move(others);
  return obs;
}
// HighwayEnv's IDM by hand (a = 3, b = -5, T = 1.5 s, delta = 4, v0 = 30 m/s) with s0 [m], the ego's speed v, its
// closing speed dv [m/s] and the centre gap d [m].
double idm_by_hand(double s0, double v, double dv, double d) {
  const double desired = s0 + v * 1.5 + v * dv / (2.0 * std::sqrt(15.0));
  return 3.0 * (1.0 - std::pow(v / 30.0, 4) - std::pow(desired / d, 2));
}
sim::VehicleState car(int id, double x, int lane, double v) {
  sim::VehicleState s;
  s.id = id;
  s.x = x;
  s.y = 4.0 * lane;
  s.lane = lane;
  s.speed = v;
  return s;
}

// The message of the std::invalid_argument that validate(params) throws, or "" if it accepts them.
template <class Params>
std::string validation_message(const Params& params) {
  try {
    agents::validate(params);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(Perception, CarsGetHtslIdsAndLongitudinalState) {
  const auto obs = road_with(100.0, 25.0, {car(7, 130.0, 1, 20.0), car(9, 90.0, 2, 28.0)});
  std::vector<htsl::Car> cars;
  agents::to_htsl_cars(obs, cars);
  ASSERT_EQ(cars.size(), 3u);
  EXPECT_EQ(cars[0].id, "ego");
  EXPECT_EQ(cars[1].id, "v7");
  EXPECT_EQ(cars[2].lane, 2);
  EXPECT_DOUBLE_EQ(cars[2].s, 90.0);
  EXPECT_EQ(agents::leader_in_lane(obs, 1), std::optional<std::size_t>(0));
  EXPECT_EQ(agents::follower_in_lane(obs, 2), std::optional<std::size_t>(1));
  EXPECT_FALSE(agents::leader_in_lane(obs, 2).has_value());
  std::vector<planning::Obstacle> obstacles;
  agents::to_obstacles(obs, 20.0, 100.0, obstacles);  // v7 is 30 m ahead: out of range
  ASSERT_EQ(obstacles.size(), 1u);
  EXPECT_DOUBLE_EQ(obstacles[0].x, 90.0);
}

TEST(Emergency, BrakesBehindACloseSlowLeaderAndCruisesOnAnEmptyLane) {
  // IDM: a = 3, v0 = 30. Empty lane at 25 m/s: 3 (1 - (25/30)^4) = 1.553 m/s^2.
  const auto free_cmd = agents::emergency_command(road_with(0.0, 25.0, {}));
  EXPECT_NEAR(free_cmd.acceleration, 3.0 * (1.0 - std::pow(25.0 / 30.0, 4)), 1e-9);
  EXPECT_NEAR(free_cmd.steering, 0.0, 1e-9);
  // Leader 15 m ahead at 15 m/s: strongly negative (lane 2's car is ignored).
  const auto close = agents::emergency_command(road_with(0.0, 25.0, {car(1, 15.0, 1, 15.0), car(2, 6.0, 2, 0.0)}));
  EXPECT_LT(close.acceleration, -5.0);
}

TEST(Emergency, NeverReversesAndSteersGentlyAtAStandstill) {
  // Stopped 6 m (centre to centre) behind a stopped car: IDM's s0 is 10 m, so IDM brakes on at v = 0
  // and HighwayEnv's vehicle would back up.
  sim::Observation stopped = road_with(0.0, 0.0, {car(1, 6.0, 1, 0.0)});
  ASSERT_LT(sim::idm_lane_keeping_command(stopped, 30.0).acceleration, 0.0);
  EXPECT_EQ(agents::emergency_command(stopped).acceleration, 0.0);
  // Creeping at 0.3 m/s: it may stop within the 1/15 s period, not beyond (v = 0.3 - 4.5 / 15 = 0).
  sim::Observation creeping = road_with(0.0, 0.3, {car(1, 6.0, 1, 0.0)});
  EXPECT_NEAR(agents::emergency_command(creeping).acceleration, -0.3 * 15.0, 1e-12);
  // The period is the observation's: a command held for 0.2 s (policy at 5 Hz) may brake only to -1.5.
  creeping.command_period = 0.2;
  EXPECT_NEAR(agents::emergency_command(creeping).acceleration, -0.3 / 0.2, 1e-12);
  // Moving backwards (from before the guard): accelerate forwards back to 0.
  sim::Observation backwards = road_with(0.0, -0.2, {car(1, 6.0, 1, 0.0)});
  EXPECT_NEAR(agents::emergency_command(backwards).acceleration, 0.2 * 15.0, 1e-12);
  // 0.4 m right of the lane centre at v = 0: HighwayEnv's law gives full lock (pi/3); the guard steers as
  // at 5 m/s, towards the centre and below the lock.
  sim::Observation offset = road_with(0.0, 0.0, {});
  offset.ego.y = 4.4;
  ASSERT_NEAR(std::abs(sim::idm_lane_keeping_command(offset, 30.0).steering), std::acos(-1.0) / 3.0, 1e-12);
  const double steer = agents::emergency_command(offset).steering;
  EXPECT_NEAR(steer, sim::lane_steering_control(4.4, 0.0, 5.0, 4.0, offset.ego.length), 1e-12);
  EXPECT_LT(steer, 0.0);  // y grows to the right: back left
  EXPECT_LT(std::abs(steer), std::acos(-1.0) / 3.0 - 0.1);
  // Behind a stopped leader it stops farther back: IDM's s0 is standoff.gap + the half lengths
  // (25 + 5 = 30 m centre to centre) instead of 10 m for a leader at standoff.stopped_speed (1 m/s) or
  // slower, blended linearly up to one at standoff.blend_speed (5 m/s: 3 m/s is half way, 20 m). IDM by hand: a = 3, b = -5, T = 1.5 s,
  // delta = 4, v0 = 30 m/s; the ego at 10 m/s, the leader 60 m ahead (centre to centre).
  const auto idm = idm_by_hand;
  const sim::Observation behind_stopped = road_with(0.0, 10.0, {car(1, 60.0, 1, 0.0)});
  EXPECT_NEAR(agents::emergency_command(behind_stopped).acceleration, idm(30.0, 10.0, 10.0, 60.0), 1e-9);  // 0.168
  EXPECT_NEAR(sim::idm_lane_keeping_command(behind_stopped, 30.0).acceleration, idm(10.0, 10.0, 10.0, 60.0), 1e-9);
  const sim::Observation behind_creeping = road_with(0.0, 10.0, {car(1, 60.0, 1, 3.0)});
  EXPECT_NEAR(agents::emergency_command(behind_creeping).acceleration, idm(20.0, 10.0, 7.0, 60.0), 1e-9);
  // At speed nothing changes: the authors' fallback.
  const sim::Observation moving = road_with(0.0, 25.0, {car(1, 15.0, 1, 15.0)});
  EXPECT_EQ(agents::emergency_command(moving).acceleration, sim::idm_lane_keeping_command(moving, 30.0).acceleration);
  EXPECT_EQ(agents::emergency_command(moving).steering, sim::idm_lane_keeping_command(moving, 30.0).steering);
}

// Braking harder than RSS needs ahead is what gets an ego rear-ended (density 2.0, seed 65: the standoff made
// IDM brake at -10 m/s^2 with a follower closing in). RSS's proper response of a rear car is braking at
// a_brake_min, and a follower is only expected to cope with a leader braking at a_brake_max; so while the ego
// keeps the RSS distance ahead and a follower is inside its own RSS distance behind the ego, the emergency
// braking is capped at a_brake_min. By hand (rho 0.1 s, a_accel = a_brake_min = a_brake_max = 5 m/s^2, 5 m
// cars): rss(front 2 m/s, rear 10 m/s) = 10 * 0.1 + 5 * 0.01 / 2 + 10.5^2 / 10 - 2^2 / 10 = 11.65 m;
// rss(front = ego at 10 m/s, rear 15 m/s) = 1.5 + 0.025 + 15.5^2 / 10 - 10 = 15.55 m.
TEST(Emergency, BrakesNoHarderThanRssNeedsWithAFollowerTooCloseBehind) {
  const htsl::RssParams rss;
  ASSERT_NEAR(htsl::rss_distance(2.0, 10.0, rss), 11.65, 1e-12);
  ASSERT_NEAR(htsl::rss_distance(10.0, 15.0, rss), 15.55, 1e-12);
  const sim::VehicleState leader = car(1, 25.0, 1, 2.0);  // bumper gap 20 m: front margin 8.35 m
  const sim::VehicleState follower = car(2, -15.0, 1, 15.0);  // bumper gap 10 m: rear margin -5.55 m
  const sim::Observation squeezed = road_with(0.0, 10.0, {leader, follower});
  EXPECT_NEAR(agents::rss_front_margin_after(squeezed, 0.0, 0.0, rss), 20.0 - 11.65, 1e-9);
  EXPECT_NEAR(agents::rss_rear_margin(squeezed, rss), 10.0 - 15.55, 1e-9);
  // IDM with the standoff blend (s0 = 0.25 * 10 + 0.75 * 30 = 25 m): 3 (1 - (1/3)^4 - (50.33 / 25)^2) = -9.19.
  const double idm = agents::emergency_command(squeezed).acceleration;
  EXPECT_NEAR(idm, 3.0 * (1.0 - std::pow(10.0 / 30.0, 4) - std::pow((40.0 + 80.0 / (2.0 * std::sqrt(15.0))) / 25.0, 2)), 1e-9);
  EXPECT_EQ(agents::rss_capped_braking(squeezed, idm, rss), -5.0);
  // Milder braking and acceleration are left as they are.
  EXPECT_EQ(agents::rss_capped_braking(squeezed, -3.0, rss), -3.0);
  EXPECT_EQ(agents::rss_capped_braking(squeezed, 1.0, rss), 1.0);
  // No follower, or one outside its RSS distance (bumper gap 20 m) or on the next lane: unchanged.
  EXPECT_EQ(agents::rss_capped_braking(road_with(0.0, 10.0, {leader}), idm, rss), idm);
  EXPECT_EQ(agents::rss_capped_braking(road_with(0.0, 10.0, {leader, car(2, -25.0, 1, 15.0)}), idm, rss), idm);
  EXPECT_EQ(agents::rss_capped_braking(road_with(0.0, 10.0, {leader, car(2, -15.0, 2, 15.0)}), idm, rss), idm);
  // Inside the RSS distance ahead (bumper gap 10 m < 11.65 m, a cut-in) the hard braking stays.
  EXPECT_EQ(agents::rss_capped_braking(road_with(0.0, 10.0, {car(1, 15.0, 1, 2.0), follower}), -9.0, rss), -9.0);
  // The cap is the configured a_brake_min.
  htsl::RssParams soft = rss;
  soft.a_brake_min = 4.0;
  EXPECT_EQ(agents::rss_capped_braking(road_with(0.0, 10.0, {follower}), -9.0, soft), -4.0);
}

// A leader about to join a queue counts as stopped as the queue's most stopped car up to queue_range (30 m) ahead of
// it on the ego's lane: the ego keeps the standoff behind the leader, not IDM's 10 m, and can still pull out when
// the leader stops (density 2.0, seed 105: it stopped 11.5 m behind and waited 48 s). The ego at 10 m/s, the leader
// 60 m ahead at 10 m/s (alone: s0 = 10 m).
TEST(Emergency, KeepsTheStandoffBehindALeaderAboutToJoinAQueue) {
  const auto accel = [](std::vector<sim::VehicleState> others, agents::EmergencyParams p = {}) {
    return agents::emergency_command(road_with(0.0, 10.0, std::move(others)), p).acceleration;
  };
  const sim::VehicleState leader = car(1, 60.0, 1, 10.0);
  EXPECT_NEAR(accel({leader}), idm_by_hand(10.0, 10.0, 0.0, 60.0), 1e-9);
  EXPECT_NEAR(accel({leader, car(2, 85.0, 1, 0.0)}), idm_by_hand(30.0, 10.0, 0.0, 60.0), 1e-9);  // stopped, 25 m on
  EXPECT_NEAR(accel({leader, car(2, 90.0, 1, 0.0)}), idm_by_hand(30.0, 10.0, 0.0, 60.0), 1e-9);  // at the range
  EXPECT_NEAR(accel({leader, car(2, 85.0, 1, 3.0)}), idm_by_hand(20.0, 10.0, 0.0, 60.0), 1e-9);  // creeping: half
  EXPECT_NEAR(accel({leader, car(2, 85.0, 1, 3.0), car(3, 88.0, 1, 0.0)}), idm_by_hand(30.0, 10.0, 0.0, 60.0), 1e-9);
  // The ego's lane is the band of sim::lane_leader, lane_width / 2 + 1 m either side of its centre (y = 4 m).
  sim::VehicleState straddling = car(2, 85.0, 1, 0.0);
  straddling.y = 6.5;
  EXPECT_NEAR(accel({leader, straddling}), idm_by_hand(30.0, 10.0, 0.0, 60.0), 1e-9);
  straddling.y = 7.5;
  EXPECT_NEAR(accel({leader, straddling}), idm_by_hand(10.0, 10.0, 0.0, 60.0), 1e-9);
  // Not: beyond the range, on another lane, behind the ego, or with queue_range 0.
  EXPECT_NEAR(accel({leader, car(2, 91.0, 1, 0.0)}), idm_by_hand(10.0, 10.0, 0.0, 60.0), 1e-9);
  EXPECT_NEAR(accel({leader, car(2, 85.0, 2, 0.0)}), idm_by_hand(10.0, 10.0, 0.0, 60.0), 1e-9);
  EXPECT_NEAR(accel({car(2, -20.0, 1, 0.0), leader}), idm_by_hand(10.0, 10.0, 0.0, 60.0), 1e-9);
  agents::EmergencyParams off;
  off.queue_range = 0.0;
  EXPECT_NEAR(accel({leader, car(2, 85.0, 1, 0.0)}, off), idm_by_hand(10.0, 10.0, 0.0, 60.0), 1e-9);
}

TEST(Emergency, BadParametersAreRejectedByName) {
  const auto message = [](const agents::EmergencyParams& p) { return validation_message(p); };
  EXPECT_EQ(message({}), "");
  agents::EmergencyParams p;
  p.steering_speed_floor = -1.0;
  EXPECT_NE(message(p).find("emergency.steering_speed_floor"), std::string::npos);
  p = {};
  p.standoff.gap = -1.0;
  EXPECT_NE(message(p).find("emergency.standoff.gap"), std::string::npos);
  p = {};
  p.standoff.stopped_speed = -1.0;
  EXPECT_NE(message(p).find("emergency.standoff.stopped_speed"), std::string::npos);
  p = {};
  p.standoff.blend_speed = 1.0;  // not above stopped_speed
  EXPECT_NE(message(p).find("emergency.standoff.blend_speed"), std::string::npos);
  p = {};
  p.target_speed = std::nan("");
  EXPECT_NE(message(p).find("emergency.target_speed"), std::string::npos);
  p = {};
  p.queue_range = -1.0;
  EXPECT_NE(message(p).find("emergency.queue_range"), std::string::npos);
  p.queue_range = std::nan("");
  EXPECT_NE(message(p).find("emergency.queue_range"), std::string::npos);
  agents::LatticeAgentParams lattice;
  lattice.emergency.steering_speed_floor = 0.0;
  EXPECT_THROW(agents::LatticeAgent{lattice}, std::invalid_argument);
}

// HighwayEnv's change_lane_policy evaluates the left lane, then the right, and keeps the last that passes
// MOBIL: where both pass it goes right (as the simulator's IDM traffic, SimMobil.HandComputedIncentive).
// Here the ego at 25 m/s is 25 m behind a 15 m/s car on lane 1 of 3; lanes 0 and 2 are empty.
TEST(IdmMobilAgent, BothSidesPassMobilAndTheRightLaneWins) {
  sim::Observation obs = road_with(100.0, 25.0, {car(2, 125.0, 1, 15.0)});
  obs.road.lanes = 3;
  const auto target_after_a_decision = [](sim::Observation o) {
    agents::IdmMobilAgent agent;
    agent.reset();
    for (int k = 0; k <= 20; ++k) {  // a decision once the 1 s delay has passed
      o.time = k / 15.0;
      agent.act(o);
    }
    return agent.last_step().target_lane;
  };
  EXPECT_EQ(target_after_a_decision(obs), 2);
  // nor does it change lanes at a near standstill (|v| < 1 m/s)
  sim::Observation stopped = road_with(100.0, 0.5, {car(2, 106.0, 1, 0.0)});
  stopped.road.lanes = 3;
  EXPECT_EQ(target_after_a_decision(stopped), 1);
  // the left lane alone passes: left
  sim::Observation left = obs;
  left.others.push_back(car(3, 110.0, 2, 15.0));
  EXPECT_EQ(target_after_a_decision(left), 0);
}

TEST(LglAgentParams, BadParametersAreRejectedByName) {
  const auto message = [](const agents::LglAgentParams& p) { return validation_message(p); };
  EXPECT_EQ(message({}), "");
  agents::LglAgentParams p;
  p.rss_candidates = 0;  // would turn every cycle with the R0 check into a fallback, silently
  EXPECT_EQ(message(p), "rss_candidates: must be >= 1, got 0");
  p = {};
  p.clamp_factor = 0.0;
  EXPECT_EQ(message(p), "clamp_factor: must be in (0, 1], got 0");
  p = {};
  p.hold_max_deviation = std::nan("");
  EXPECT_NE(message(p).find("hold_max_deviation"), std::string::npos);
  p = {};
  p.rss_recover_time = 0.0;
  EXPECT_NE(message(p).find("rss_recover_time"), std::string::npos);
  p = {};
  p.selection.front_range = -1.0;
  EXPECT_NE(message(p).find("selection.front_range"), std::string::npos);
  p = {};
  p.rss.a_brake_max = 0.0;
  EXPECT_NE(message(p).find("rss.a_brake_max"), std::string::npos);
  p = {};
  p.rss_candidates = -1;
  EXPECT_THROW(agents::LglLatticeAgent{p}, std::invalid_argument);
}

TEST(Percentile, InterpolatesBetweenOrderStatistics) {
  EXPECT_EQ(agents::percentile({}, 0.5), 0.0);
  EXPECT_DOUBLE_EQ(agents::percentile({3.0, 1.0, 2.0}, 0.5), 2.0);
  EXPECT_DOUBLE_EQ(agents::percentile({1.0, 2.0}, 0.25), 1.25);
  EXPECT_DOUBLE_EQ(agents::percentile({5.0, 1.0}, 1.0), 5.0);
}

namespace {
// A straight trajectory along +x at y = 4 from (x0, v0) with constant acceleration a, points every 0.1 s.
planning::Trajectory constant_acceleration(double t0, double x0, double v0, double a) {
  planning::Trajectory tr;
  tr.t0 = t0;
  for (int k = 0; k <= 40; ++k) {
    const double t = 0.1 * k;
    planning::TrajectoryPoint p;
    p.t = t;
    p.x = x0 + v0 * t + 0.5 * a * t * t;
    p.y = 4.0;
    p.speed = v0 + a * t;
    p.acceleration = a;
    p.s = p.x;
    tr.points.push_back(p);
  }
  return tr;
}
}  // namespace

// A car exactly on a trajectory it already follows gets that trajectory's acceleration back, whatever the
// preview: position and speed errors are zero at t_now + preview once the car is advanced with the command
// it holds. The old projection at constant speed added k_speed * a * preview (speed) and k_position * a *
// preview^2 / 2 (position): -6 -> -6.41 m/s^2 at preview 1/30 s and -6.82 at 1/15 s (printed once).
TEST(PursueWithPreview, ACarOnItsTrajectoryGetsTheTrajectorysAcceleration) {
  const planning::PurePursuitParams pursuit;
  for (const double a : {-6.0, 0.0, 2.5}) {
    for (const double preview : {0.0, 1.0 / 30.0, 1.0 / 15.0}) {
      const planning::Trajectory tr = constant_acceleration(10.0, 100.0, 25.0, a);
      const planning::BicycleState car{100.0, 4.0, 0.0, 25.0, a, 0.0};
      const planning::ControlCommand c = agents::pursue_with_preview(car, tr, 10.0, preview, pursuit);
      // 0.01: pure pursuit interpolates the reference position linearly between points 0.1 s apart,
      // off the parabola by up to |a| * 0.1^2 / 8 = 0.0075 m (times k_position 1 /s^2).
      EXPECT_NEAR(c.acceleration, a, 0.01) << "a " << a << " preview " << preview;
      EXPECT_NEAR(c.steering, 0.0, 1e-9);
    }
  }
}

// The speed error is the one at the preview time: a car that holds a harder braking than its trajectory is
// told to brake less, by k_speed times the speed difference it will have then.
TEST(PursueWithPreview, TheSpeedErrorIsTheOneAtThePreviewTime) {
  const planning::PurePursuitParams pursuit;  // k_speed 2 /s, k_position 1 /s^2
  const double preview = 0.1;
  const planning::Trajectory tr = constant_acceleration(0.0, 0.0, 20.0, -2.0);
  const planning::BicycleState car{0.0, 4.0, 0.0, 20.0, -6.0, 0.0};  // holds -6 instead of -2
  const planning::ControlCommand c = agents::pursue_with_preview(car, tr, 0.0, preview, pursuit);
  // At 0.1 s: reference speed 19.8, car 19.4 (+0.4 m/s -> +0.8); reference x 1.99, car 1.97 (+0.02 m
  // -> +0.02); feed-forward -2: -2 + 0.8 + 0.02 = -1.18 m/s^2.
  EXPECT_NEAR(c.acceleration, -1.18, 1e-6);
}

// A car braking to a stop within the preview is advanced to its stop, not past it into reversing (0.2 m/s at
// -8 m/s^2 stops after 0.025 s, within the 1/30 s preview): the same command as pure pursuit from the stopped
// state, worked out by hand.
TEST(PursueWithPreview, ABrakingCarIsAdvancedToItsStopAtMost) {
  const planning::PurePursuitParams pursuit;
  const planning::Trajectory tr = constant_acceleration(0.0, 0.0, 0.0, 0.0);  // stand still at x = 0
  const planning::BicycleState car{0.0, 4.0, 0.0, 0.2, -8.0, 0.0};
  planning::BicycleState stopped = car;
  stopped.x = (0.2 - 0.5 * 8.0 * 0.025) * 0.025;  // 0.0025 m
  stopped.speed = 0.0;
  const double preview = 1.0 / 30.0;
  const planning::ControlCommand c = agents::pursue_with_preview(car, tr, 0.0, preview, pursuit);
  const planning::ControlCommand expected = planning::pure_pursuit(stopped, tr, preview, pursuit);
  EXPECT_NEAR(c.acceleration, expected.acceleration, 1e-12);
  // without the clamp the car would be predicted at -0.067 m/s, and the speed term would push it forward
  planning::BicycleState reversing = car;
  reversing.x = (0.2 - 0.5 * 8.0 * preview) * preview;
  reversing.speed = 0.2 - 8.0 * preview;
  EXPECT_GT(planning::pure_pursuit(reversing, tr, preview, pursuit).acceleration, expected.acceleration + 0.1);
}

namespace {
// A held trajectory from the ego's position straight to (x, y) at `speed`, 2 s long.
planning::Trajectory held_to(double x0, double y0, double x, double y, double speed) {
  planning::Trajectory tr;
  for (int k = 0; k <= 20; ++k) {
    planning::TrajectoryPoint p;
    p.t = 0.1 * k;
    p.x = x0 + (x - x0) * k / 20.0;
    p.y = y0 + (y - y0) * k / 20.0;
    p.speed = speed;
    tr.points.push_back(p);
  }
  return tr;
}
}  // namespace

// The hold's standoff rule by hand: the ego at x = 100 on lane 0 (y = 0), 4 m lanes, 5 m cars, standoff 25 m
// behind a car at 1 m/s or slower.
TEST(KeepsStandoff, AHoldMayNotCreepDeeperIntoTheStandoffWhileMoving) {
  const guidance::Standoff standoff;  // 25 m, stopped at 1 m/s, none from 5 m/s
  sim::Observation obs;
  obs.ego.x = 100.0;
  obs.ego.y = 0.0;
  auto keeps = [&](const planning::Trajectory& held, double car_x, double car_y, double car_speed) {
    const std::vector<planning::Obstacle> cars{{car_x, car_y, 0.0, car_speed, 5.0, 2.0}};
    return agents::keeps_standoff(held, cars, obs, standoff, 5.0);
  };
  // a stopped car 35 m ahead (bumper gap): a hold ending 15 m behind it at 5 m/s enters the standoff, one
  // ending 30 m behind it does not, and one that stops there may be held
  EXPECT_FALSE(keeps(held_to(100, 0, 120, 0, 5.0), 140, 0, 0.0));
  EXPECT_TRUE(keeps(held_to(100, 0, 105, 0, 5.0), 140, 0, 0.0));
  EXPECT_TRUE(keeps(held_to(100, 0, 120, 0, 0.5), 140, 0, 0.0));
  // already inside (20 m): no deeper while moving, staying where it is is fine
  EXPECT_FALSE(keeps(held_to(100, 0, 100.5, 0, 3.0), 125, 0, 0.0));
  EXPECT_TRUE(keeps(held_to(100, 0, 100.0, 0, 3.0), 125, 0, 0.0));
  // a pull-out: ending beside the car on the next lane or past it is not held back
  EXPECT_TRUE(keeps(held_to(100, 0, 138, 4, 5.0), 140, 0, 0.0));
  EXPECT_TRUE(keeps(held_to(100, 0, 150, 4, 5.0), 140, 0, 0.0));
  // into a lane with a stopped car ahead: the full standoff there (it was not checked when the rule looked
  // at the ego's current lane only)
  EXPECT_FALSE(keeps(held_to(100, 0, 125, 4, 5.0), 140, 4, 0.0));
  EXPECT_TRUE(keeps(held_to(100, 0, 105, 4, 5.0), 140, 4, 0.0));
  // a car braking to a stop (3 m/s: half the standoff, 12.5 m, predicted 6 m further in 2 s) and a moving one
  EXPECT_FALSE(keeps(held_to(100, 0, 120, 0, 5.0), 130, 0, 3.0));  // 130 + 6 - 120 - 5 = 11 < 12.5
  EXPECT_TRUE(keeps(held_to(100, 0, 118, 0, 5.0), 130, 0, 3.0));   // 13 >= 12.5
  EXPECT_TRUE(keeps(held_to(100, 0, 120, 0, 5.0), 130, 0, 10.0));
}
