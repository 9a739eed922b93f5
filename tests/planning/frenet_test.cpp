#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <random>

#include "lgl/planning/frenet.hpp"
#include "lgl/planning/vehicle_model.hpp"

using namespace lgl::planning;

namespace {

// The six fields of a state in declaration order, for field-by-field comparison.
std::array<double, 6> fields(const CartesianState& c) {
  return {c.x, c.y, c.heading, c.speed, c.acceleration, c.curvature};
}
std::array<double, 6> fields(const FrenetState& f) { return {f.s, f.s_d, f.s_dd, f.l, f.l_d, f.l_dd}; }

template <class State>
void expect_fields_near(const State& got, const State& want, double tol) {
  const auto g = fields(got), w = fields(want);
  for (std::size_t i = 0; i < g.size(); ++i) EXPECT_NEAR(g[i], w[i], tol) << "field " << i;
}

}  // namespace

TEST(Frenet, HighwayConventionLaneCentres) {
  const RoadGeometry road{4, 4.0};
  const StraightReferenceLine ref = highway_reference_line(road.lane_width);
  // HighwayEnv: lane k centre at y = 4k; here l = (k + 0.5) * 4.
  for (int k = 0; k < 4; ++k) {
    double x, y;
    ref.to_xy(10.0, road.lane_center_l(k), x, y);
    EXPECT_DOUBLE_EQ(x, 10.0);
    EXPECT_DOUBLE_EQ(y, 4.0 * k);
    EXPECT_EQ(road.lane_of_l(road.lane_center_l(k)), k);
  }
  EXPECT_EQ(road.lane_of_l(-1.0), 0);
  EXPECT_EQ(road.lane_of_l(99.0), 3);
  // a boundary (y = 2 m, l = 4 m) goes to the lower lane, as the simulator's lane_at does
  EXPECT_EQ(road.lane_of_l(4.0), 0);
  EXPECT_EQ(road.lane_of_l(std::nextafter(4.0, 5.0)), 1);
  EXPECT_EQ(road.lane_of_l(0.0), 0);
}

TEST(Frenet, CartesianToFrenetToCartesianRoundTrip) {
  std::mt19937_64 rng(2026);
  std::uniform_real_distribution<double> pos(-500, 500), head(-1.2, 1.2), speed(0.5, 40),
      acc(-10, 10), curv(-0.2, 0.2);
  const StraightReferenceLine ref(-2.0, 3.0);
  for (int i = 0; i < 1000; ++i) {
    const CartesianState c{pos(rng), pos(rng), head(rng), speed(rng), acc(rng), curv(rng)};
    expect_fields_near(ref.to_cartesian(ref.to_frenet(c)), c, 1e-9);
  }
}

TEST(Frenet, FrenetToCartesianToFrenetRoundTrip) {
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> s(-100, 900), sd(1.0, 40), sdd(-8, 8), l(-2, 16),
      ld(-3, 3), ldd(-3, 3);
  const StraightReferenceLine ref = highway_reference_line(4.0);
  for (int i = 0; i < 1000; ++i) {
    const FrenetState f{s(rng), sd(rng), sdd(rng), l(rng), ld(rng), ldd(rng)};
    expect_fields_near(ref.to_frenet(ref.to_cartesian(f)), f, 1e-9);
  }
}

TEST(Frenet, CurvatureOfCircularMotion) {
  // Uniform circular motion of radius R at speed v: l_dd = v^2 / R when moving along +s at the
  // instant; the Cartesian curvature must be 1/R, turning to +y.
  const StraightReferenceLine ref;
  const double v = 20.0, R = 50.0;
  const CartesianState c = ref.to_cartesian(FrenetState{0, v, 0, 0, 0, v * v / R});
  EXPECT_NEAR(c.curvature, 1.0 / R, 1e-12);
  EXPECT_NEAR(c.heading, 0.0, 1e-12);
  EXPECT_NEAR(c.acceleration, 0.0, 1e-12);
}

TEST(VehicleModel, SteeringCurvatureInverse) {
  const double L = 5.0;
  for (double delta = -0.78; delta <= 0.78; delta += 0.01) {
    EXPECT_NEAR(steering_from_curvature(curvature_from_steering(delta, L), L), delta, 1e-9);
  }
  // Max steering pi/4 gives beta = atan(1/2) and kappa = 2 sin(beta) / L = 0.178885 (hand value).
  EXPECT_NEAR(curvature_from_steering(M_PI / 4, L), 2 * std::sin(std::atan(0.5)) / 5.0, 1e-12);
  EXPECT_NEAR(curvature_from_steering(M_PI / 4, L), 0.1788854, 1e-6);
}
