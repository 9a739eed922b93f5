#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "lgl/agents/agent.hpp"
#include "lgl/agents/emergency.hpp"
#include "lgl/agents/perception.hpp"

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

TEST(Percentile, InterpolatesBetweenOrderStatistics) {
  EXPECT_EQ(agents::percentile({}, 0.5), 0.0);
  EXPECT_DOUBLE_EQ(agents::percentile({3.0, 1.0, 2.0}, 0.5), 2.0);
  EXPECT_DOUBLE_EQ(agents::percentile({1.0, 2.0}, 0.25), 1.25);
  EXPECT_DOUBLE_EQ(agents::percentile({5.0, 1.0}, 1.0), 5.0);
}
