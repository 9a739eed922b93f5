#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "lgl/planning/geometry.hpp"
#include "lgl/planning/lattice.hpp"
#include "lgl/planning/pure_pursuit.hpp"

using namespace lgl::planning;

namespace {

constexpr double kDt = 1.0 / 15.0;  // HighwayEnv simulation step used by the authors
constexpr double kL = 5.0;

// Own copy of HighwayEnv's Vehicle.step (highway_env.md §4), explicit Euler, pre-step values.
void bicycle_step(BicycleState& c, double acc, double steer, double dt) {
  c.acceleration = acc;
  c.steering = steer;
  const double beta = std::atan(0.5 * std::tan(steer));
  const double v = c.speed;
  c.x += v * std::cos(c.heading + beta) * dt;
  c.y += v * std::sin(c.heading + beta) * dt;
  c.heading += v * std::sin(beta) / (kL / 2) * dt;
  c.speed += acc * dt;
}

double cross_track(const Trajectory& tr, double x, double y) {
  double best = 1e18;
  const auto& p = tr.points;
  for (std::size_t i = 0; i + 1 < p.size(); ++i) {
    const double dx = p[i + 1].x - p[i].x, dy = p[i + 1].y - p[i].y;
    const double len2 = dx * dx + dy * dy;
    const double u = len2 > 0 ? std::clamp(((x - p[i].x) * dx + (y - p[i].y) * dy) / len2, 0.0, 1.0) : 0.0;
    best = std::min(best, std::hypot(p[i].x + u * dx - x, p[i].y + u * dy - y));
  }
  return best;
}

// Reference x at trajectory time t, linearly interpolated.
double x_at(const Trajectory& tr, double t) {
  const auto& p = tr.points;
  for (std::size_t i = 0; i + 1 < p.size(); ++i)
    if (t <= p[i + 1].t) return p[i].x + (t - p[i].t) / (p[i + 1].t - p[i].t) * (p[i + 1].x - p[i].x);
  return p.back().x;
}

Trajectory straight(double y, double v, double duration) {
  Trajectory tr;
  for (double t = 0; t <= duration + 1e-9; t += 0.1)
    tr.points.push_back(TrajectoryPoint{t, v * t, y, 0.0, v, 0.0, 0.0, v * t, y + 2.0});
  return tr;
}

}  // namespace

TEST(PurePursuit, SlipAngleGivesCircleThroughTarget) {
  // Drive the model at the commanded constant steering; the centre must pass the target point.
  for (double gamma : {-0.6, -0.2, 0.1, 0.4, 0.9}) {
    const double d = 12.0;
    const double beta = pursuit_slip_angle(gamma, d, kL);
    const double delta = std::atan(2.0 * std::tan(beta));
    BicycleState c{0, 0, 0, 10.0, 0, delta};
    const double tx = d * std::cos(gamma), ty = d * std::sin(gamma);
    double closest = 1e9;
    for (int i = 0; i < 20000; ++i) {
      bicycle_step(c, 0.0, delta, 1e-4);
      closest = std::min(closest, std::hypot(c.x - tx, c.y - ty));
    }
    EXPECT_LT(closest, 2e-3) << "gamma " << gamma;
  }
}

TEST(PurePursuit, ConvergesOnAStraightLane) {
  const Trajectory tr = straight(4.0, 25.0, 60.0);
  BicycleState car{0.0, 5.0, 0.05, 20.0, 0.0, 0.0};
  double max_late = 0.0, max_speed_err = 0.0, max_late_3s = 0.0;
  for (int k = 0; k < 15 * 20; ++k) {
    const double t = k * kDt;
    const ControlCommand u = pure_pursuit(car, tr, t);
    EXPECT_LE(std::abs(u.steering), M_PI / 4 + 1e-12);
    EXPECT_LE(std::abs(u.acceleration), 10.0 + 1e-12);
    bicycle_step(car, u.acceleration, u.steering, kDt);
    if (t > 3.0) max_late_3s = std::max(max_late_3s, std::abs(car.y - 4.0));
    if (t > 8.0) {
      max_late = std::max(max_late, std::abs(car.y - 4.0));
      max_speed_err = std::max(max_speed_err, std::abs(car.speed - 25.0));
    }
  }
  std::printf("straight: max |lateral error| after 8 s = %.4f m, max |speed error| = %.4f m/s\n",
              max_late, max_speed_err);
  EXPECT_LT(max_late_3s, 0.05);    // documented bound (docs/planning.md): 1 m offset gone in 3 s
  EXPECT_LT(max_late, 0.02);       // documented bound (docs/planning.md)
  EXPECT_LT(max_speed_err, 0.05);  // documented bound
}

TEST(PurePursuit, TracksALatticeLaneChange) {
  const RoadGeometry road{4, 4.0};
  LatticePlanner planner({}, road);
  SltvBoxParams p;
  p.l_band = {8.0, 12.0};  // lane 2
  p.t = {4.0, 4.0, 1};
  p.v = {30.0, 30.0, 1};
  const SltvBoxRegion region(p);
  Trajectory tr;
  ASSERT_TRUE(planner.plan({CartesianState{0.0, 4.0, 0.0, 30.0, 0.0, 0.0}, &region, {}, nullptr, 0.0}, tr).ok());
  // Extend the plan's constant-velocity tail so the run can go past 4 s.
  LatticeParams longer;
  longer.horizon = 10.0;
  LatticePlanner planner10(longer, road);
  ASSERT_TRUE(planner10.plan({CartesianState{0.0, 4.0, 0.0, 30.0, 0.0, 0.0}, &region, {}, nullptr, 0.0}, tr).ok());

  BicycleState car{0.0, 4.0, 0.0, 30.0, 0.0, 0.0};
  double max_ct = 0.0, max_lon = 0.0, final_lat = 0.0;
  for (int k = 0; k < 15 * 8; ++k) {
    const double t = k * kDt;
    const ControlCommand u = pure_pursuit(car, tr, t);
    bicycle_step(car, u.acceleration, u.steering, kDt);
    max_ct = std::max(max_ct, cross_track(tr, car.x, car.y));
    max_lon = std::max(max_lon, std::abs(car.x - x_at(tr, t + kDt)));
    final_lat = std::abs(car.y - 8.0);
  }
  std::printf("lane change: max cross-track %.4f m, max along-track %.4f m, final |y - 8| %.4f m\n",
              max_ct, max_lon, final_lat);
  EXPECT_LT(max_ct, 0.15);     // documented bound (docs/planning.md)
  EXPECT_LT(max_lon, 0.25);    // documented bound
  EXPECT_LT(final_lat, 0.05);
}

// A reference heading towards -x alternates between pi - 0.01 and -pi + 0.01 (the same direction): the
// longitudinal reference must be interpolated the short way round (review 24: the plain interpolation passed
// through heading 0, turned the along-track error around and braked a car 1 m behind its reference).
TEST(PurePursuit, ReferenceHeadingIsInterpolatedAcrossPi) {
  const double pi = std::acos(-1.0);
  Trajectory tr;
  for (int k = 0; k <= 40; ++k) {
    const double t = 0.1 * k;
    tr.points.push_back(TrajectoryPoint{t, -10.0 * t, 0.0, k % 2 ? -pi + 0.01 : pi - 0.01, 10.0, 0.0, 0.0, 0.0, 0.0});
  }
  // 1 m behind the reference at t = 0.15 (reference at x = -1.5), at its speed: a = k_position * 1 m
  const BicycleState car{-0.5, 0.0, pi, 10.0, 0.0, 0.0};
  const PurePursuitParams p;
  EXPECT_NEAR(pure_pursuit(car, tr, 0.15, p).acceleration, p.k_position * 1.0, 1e-3);
}

TEST(PurePursuit, EmptyTrajectoryBrakes) {
  const ControlCommand u = pure_pursuit(BicycleState{0, 0, 0, 20, 0, 0}, Trajectory{}, 0.0);
  EXPECT_DOUBLE_EQ(u.acceleration, -10.0);
  EXPECT_DOUBLE_EQ(u.steering, 0.0);
}

TEST(PurePursuit, ClosedLoopReplanningPassesASlowCarWithoutContact) {
  // The authors' loop: plan every 1/15 s from the current state, track with pure pursuit.
  const RoadGeometry road{4, 4.0};
  LatticePlanner planner({}, road);
  const DefaultRegion region(DefaultRegionParams{road});
  BicycleState car{0.0, 4.0, 0.0, 30.0, 0.0, 0.0};
  std::vector<Obstacle> obs{{40.0, 4.0, 0.0, 20.0, 5.0, 2.0}, {-20.0, 12.0, 0.0, 25.0, 5.0, 2.0}};
  Trajectory tr, prev;
  double min_gap = 1e9;
  int failures = 0;
  for (int k = 0; k < 15 * 12; ++k) {
    const double t = k * kDt;
    const PlanResult r = planner.plan({motion_state(car, kL), &region, obs, prev.points.empty() ? nullptr : &prev, t}, tr);
    if (r.ok()) {
      prev = tr;
    } else {
      ++failures;
    }
    const ControlCommand u = pure_pursuit(car, prev, t);
    bicycle_step(car, u.acceleration, u.steering, kDt);
    for (auto& o : obs) o.x += o.speed * kDt;
    for (const auto& o : obs) {
      EXPECT_FALSE(boxes_overlap({car.x, car.y, car.heading, 5.0, 2.0}, {o.x, o.y, 0.0, 5.0, 2.0}))
          << "contact at t = " << t;
      min_gap = std::min(min_gap, std::hypot(car.x - o.x, car.y - o.y));
    }
  }
  std::printf("closed loop: plan failures %d, min centre distance %.2f m, final x %.1f (slow car %.1f), lane y %.2f\n",
              failures, min_gap, car.x, obs[0].x, car.y);
  EXPECT_EQ(failures, 0);
  EXPECT_GT(car.x, obs[0].x + 5.0);  // it overtook
  EXPECT_GT(car.speed, 25.0);
}
