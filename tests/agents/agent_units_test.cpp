#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "lgl/agents/agent.hpp"
#include "lgl/agents/emergency.hpp"
#include "lgl/agents/lattice_agent.hpp"
#include "lgl/agents/perception.hpp"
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
sim::VehicleState car(int id, double x, int lane, double v) {
  sim::VehicleState s;
  s.id = id;
  s.x = x;
  s.y = 4.0 * lane;
  s.lane = lane;
  s.speed = v;
  return s;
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
  const auto idm = [](double s0, double v, double dv, double d) {
    const double desired = s0 + v * 1.5 + v * dv / (2.0 * std::sqrt(15.0));
    return 3.0 * (1.0 - std::pow(v / 30.0, 4) - std::pow(desired / d, 2));
  };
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

TEST(Emergency, BadParametersAreRejectedByName) {
  auto message = [](agents::EmergencyParams p) -> std::string {
    try {
      agents::validate(p);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  };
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
  agents::LatticeAgentParams lattice;
  lattice.emergency.steering_speed_floor = 0.0;
  EXPECT_THROW(agents::LatticeAgent{lattice}, std::invalid_argument);
}

TEST(Percentile, InterpolatesBetweenOrderStatistics) {
  EXPECT_EQ(agents::percentile({}, 0.5), 0.0);
  EXPECT_DOUBLE_EQ(agents::percentile({3.0, 1.0, 2.0}, 0.5), 2.0);
  EXPECT_DOUBLE_EQ(agents::percentile({1.0, 2.0}, 0.25), 1.25);
  EXPECT_DOUBLE_EQ(agents::percentile({5.0, 1.0}, 1.0), 5.0);
}
