#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "lgl/planning/trajectory.hpp"

using namespace lgl::planning;

namespace {
TrajectoryPoint point(double t, double x, double y, double heading, double speed) {
  TrajectoryPoint p;
  p.t = t;
  p.x = x;
  p.y = y;
  p.heading = heading;
  p.speed = speed;
  p.acceleration = 2.0 * t;
  p.s = x;
  p.l = y;
  return p;
}
}  // namespace

TEST(StateAt, InterpolatesBetweenTheSamplesAroundTheTime) {
  Trajectory traj;
  traj.points = {point(0.0, 0.0, 0.0, 0.0, 30.0), point(0.1, 3.0, 0.2, 0.1, 31.0), point(0.2, 6.2, 0.6, 0.2, 32.0)};
  // 1/15 s is two thirds of the way from the first sample to the second
  const TrajectoryPoint q = state_at(traj, 1.0 / 15.0);
  EXPECT_DOUBLE_EQ(q.t, 1.0 / 15.0);
  EXPECT_NEAR(q.x, 2.0, 1e-12);
  EXPECT_NEAR(q.y, 0.2 * 2.0 / 3.0, 1e-12);
  EXPECT_NEAR(q.heading, 0.1 * 2.0 / 3.0, 1e-12);
  EXPECT_NEAR(q.speed, 30.0 + 2.0 / 3.0, 1e-12);
  EXPECT_NEAR(q.acceleration, 2.0 / 15.0, 1e-12);
  EXPECT_NEAR(q.s, 2.0, 1e-12);
  // 0.15 s: half way between the second and third
  EXPECT_NEAR(state_at(traj, 0.15).x, 4.6, 1e-12);
  // a sample's own time gives the sample
  EXPECT_DOUBLE_EQ(state_at(traj, 0.1).x, 3.0);
  EXPECT_DOUBLE_EQ(state_at(traj, 0.2).x, 6.2);
}

TEST(StateAt, OutsideTheSamplesGivesTheEndSample) {
  Trajectory traj;
  traj.points = {point(0.0, 1.0, 0.0, 0.0, 30.0), point(0.1, 4.0, 0.0, 0.0, 30.0)};
  EXPECT_DOUBLE_EQ(state_at(traj, -0.5).x, 1.0);
  EXPECT_DOUBLE_EQ(state_at(traj, -0.5).t, -0.5);
  EXPECT_DOUBLE_EQ(state_at(traj, 7.0).x, 4.0);
  traj.points.resize(1);
  EXPECT_DOUBLE_EQ(state_at(traj, 0.05).x, 1.0);
}

TEST(StateAt, HeadingTurnsTheShortWayAcrossPi) {
  Trajectory traj;
  const double pi = std::numbers::pi;
  traj.points = {point(0.0, 0.0, 0.0, pi - 0.1, 1.0), point(1.0, 0.0, 0.0, -pi + 0.1, 1.0)};
  // half way from pi - 0.1 to -pi + 0.1 the short way is pi, not 0
  EXPECT_NEAR(std::abs(state_at(traj, 0.5).heading), pi, 1e-12);
}
