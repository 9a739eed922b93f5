#include <gtest/gtest.h>

#include <random>

#include "lgl/planning/polynomial.hpp"

using namespace lgl::planning;

namespace {
// Tolerance relative to the magnitudes involved (values up to ~1e3, T up to 8 s).
constexpr double kTol = 1e-9;
}

TEST(Polynomial, QuinticMatchesBoundaryConditionsOverRandomConditions) {
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> pos(-200.0, 200.0), vel(-40.0, 40.0), acc(-10.0, 10.0),
      dur(0.2, 8.0);
  for (int i = 0; i < 2000; ++i) {
    const double x0 = pos(rng), v0 = vel(rng), a0 = acc(rng);
    const double x1 = pos(rng), v1 = vel(rng), a1 = acc(rng), T = dur(rng);
    const Polynomial p = quintic(x0, v0, a0, x1, v1, a1, T);
    const double scale = 1.0 + std::abs(x1) + std::abs(x0);
    EXPECT_NEAR(p.value(0), x0, kTol);
    EXPECT_NEAR(p.d1(0), v0, kTol);
    EXPECT_NEAR(p.d2(0), a0, kTol);
    EXPECT_NEAR(p.value(T), x1, kTol * scale);
    EXPECT_NEAR(p.d1(T), v1, kTol * scale);
    EXPECT_NEAR(p.d2(T), a1, kTol * scale);
  }
}

TEST(Polynomial, QuarticMatchesBoundaryConditionsOverRandomConditions) {
  std::mt19937_64 rng(777);
  std::uniform_real_distribution<double> pos(-200.0, 200.0), vel(-40.0, 40.0), acc(-10.0, 10.0),
      dur(0.2, 8.0);
  for (int i = 0; i < 2000; ++i) {
    const double x0 = pos(rng), v0 = vel(rng), a0 = acc(rng), v1 = vel(rng), a1 = acc(rng),
                 T = dur(rng);
    const Polynomial p = quartic(x0, v0, a0, v1, a1, T);
    EXPECT_NEAR(p.value(0), x0, kTol);
    EXPECT_NEAR(p.d1(0), v0, kTol);
    EXPECT_NEAR(p.d2(0), a0, kTol);
    EXPECT_NEAR(p.d1(T), v1, kTol * 100);
    EXPECT_NEAR(p.d2(T), a1, kTol * 100);
    EXPECT_EQ(p.c[5], 0.0);
  }
}

TEST(Polynomial, DerivativesMatchFiniteDifferences) {
  const Polynomial p = quintic(1.0, 2.0, -3.0, 50.0, 10.0, 1.0, 4.0);
  const double h = 1e-5;
  for (double t : {0.3, 1.7, 3.9}) {
    EXPECT_NEAR(p.d1(t), (p.value(t + h) - p.value(t - h)) / (2 * h), 1e-5);
    EXPECT_NEAR(p.d2(t), (p.d1(t + h) - p.d1(t - h)) / (2 * h), 1e-5);
    EXPECT_NEAR(p.d3(t), (p.d2(t + h) - p.d2(t - h)) / (2 * h), 1e-5);
  }
}

TEST(Polynomial, KnownLaneChangeProfile) {
  // Rest-to-rest quintic over d in T: x(t) = d (10 u^3 - 15 u^4 + 6 u^5), u = t/T (hand-derived).
  const double d = 4.0, T = 4.0;
  const Polynomial p = quintic(0, 0, 0, d, 0, 0, T);
  EXPECT_NEAR(p.c[3], 10 * d / (T * T * T), 1e-12);
  EXPECT_NEAR(p.c[4], -15 * d / (T * T * T * T), 1e-12);
  EXPECT_NEAR(p.c[5], 6 * d / (T * T * T * T * T), 1e-12);
  EXPECT_NEAR(p.value(T / 2), d / 2, 1e-12);
  // Its squared jerk integral is 720 d^2 / T^5.
  EXPECT_NEAR(p.squared_jerk_integral(T), 720 * d * d / std::pow(T, 5), 1e-9);
}

TEST(Polynomial, SquaredJerkIntegralMatchesQuadrature) {
  const Polynomial p = quartic(0.0, 25.0, 1.0, 30.0, 0.0, 3.0);
  const double T = 3.0;
  const int n = 20000;
  double sum = 0.0;
  for (int i = 0; i < n; ++i) {
    const double t = (i + 0.5) * T / n;
    sum += p.d3(t) * p.d3(t) * T / n;
  }
  EXPECT_NEAR(p.squared_jerk_integral(T), sum, 1e-6 * (1 + sum));
}
