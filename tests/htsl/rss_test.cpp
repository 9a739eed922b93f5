#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>

#include "lgl/htsl/model.hpp"

using namespace lgl::htsl;

namespace {
Car car(const char* id, double s, double v, double length = 5.0, int lane = 0) {
  Car c;
  c.id = id;
  c.s = s;
  c.v = v;
  c.length = length;
  c.lane = lane;
  return c;
}
// Just past a class boundary: beyond the 1 nm within which a position counts as on it (docs/htsl.md).
double up(double x) { return x + 2e-9; }
double down(double x) { return x - 2e-9; }
}  // namespace

TEST(Rss, EqualSpeeds25WithDefaults) {
  // 25*0.1 + 0.5*5*0.01 + 25.5^2/10 - 25^2/10 = 2.5 + 0.025 + 65.025 - 62.5 = 5.05
  EXPECT_NEAR(rss_distance(25.0, 25.0, RssParams{}), 5.05, 1e-12);
}

TEST(Rss, RearFasterThanFront) {
  // v_r = 30, v_f = 20: 3 + 0.025 + 30.5^2/10 - 20^2/10 = 3.025 + 93.025 - 40 = 56.05
  EXPECT_NEAR(rss_distance(20.0, 30.0, RssParams{}), 56.05, 1e-12);
}

TEST(Rss, StandingCars) {
  // v = 0: 0 + 0.025 + 0.5^2/10 - 0 = 0.05
  EXPECT_NEAR(rss_distance(0.0, 0.0, RssParams{}), 0.05, 1e-12);
}

TEST(Rss, ClippedAtZeroForSlowRearFastFront) {
  // v_r = 10, v_f = 30: 1 + 0.025 + 10.5^2/10 - 90 = -77.95 -> 0
  EXPECT_EQ(rss_distance(30.0, 10.0, RssParams{}), 0.0);
}

TEST(Rss, NonDefaultParameters) {
  // rho 0.5, a1 2, a2 4, a3 8, v = 20 both: 10 + 0.25 + 21^2/8 - 20^2/16 = 10.25 + 55.125 - 25 = 40.375
  RssParams p;
  p.rho = 0.5;
  p.a_accel = 2.0;
  p.a_brake_min = 4.0;
  p.a_brake_max = 8.0;
  EXPECT_NEAR(rss_distance(20.0, 20.0, p), 40.375, 1e-12);
}

TEST(Rss, ValidateRejectsBadParameters) {
  const auto message = [](const RssParams& bad) {
    try {
      validate(bad);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  RssParams p;
  p.a_brake_min = 0.0;
  EXPECT_EQ(message(p), "rss.a_brake_min: must be in (0, 100], got 0");
  p = RssParams{};
  p.a_brake_max = 100.5;
  EXPECT_EQ(message(p), "rss.a_brake_max: must be in (0, 100], got 100.5");
  p.a_brake_max = 100.0;
  EXPECT_NO_THROW(validate(p));
  p = RssParams{};
  p.rho = std::nan("");
  EXPECT_THROW(validate(p), std::invalid_argument);
  EXPECT_NO_THROW(validate(RssParams{}));
}

TEST(DistanceClass, BoundariesAheadEqualSpeeds) {
  const RssParams p;
  const Car rear = car("r", 0.0, 25.0);
  const double len12 = 5.0;
  const double rss = rss_distance(25.0, 25.0, p);  // 5.05, checked above
  ASSERT_NEAR(len12 + rss, 10.05, 1e-12);
  EXPECT_EQ(distance_class(car("f", 0.0, 25.0), rear, p), 0);
  EXPECT_EQ(distance_class(car("f", 2.5, 25.0), rear, p), 0);
  EXPECT_EQ(distance_class(car("f", len12, 25.0), rear, p), 0);             // exactly len12
  EXPECT_EQ(distance_class(car("f", up(len12), 25.0), rear, p), 1);         // just above
  EXPECT_EQ(distance_class(car("f", 8.0, 25.0), rear, p), 1);
  EXPECT_EQ(distance_class(car("f", len12 + rss, 25.0), rear, p), 1);       // exactly len12 + rss
  EXPECT_EQ(distance_class(car("f", up(len12 + rss), 25.0), rear, p), 2);   // just above
  EXPECT_EQ(distance_class(car("f", 500.0, 25.0), rear, p), 2);
}

// Cars placed at a boundary by decimal numbers, as a user writes them (the spec's boundaries are inclusive).
// Eq. 7 subtracts two nearly equal squares: equal speeds of 20 m/s give 4.0499999999999972 for 2 + 0.025 +
// 42.025 - 40 = 4.05, and loc12 = 8.3 - 3.3 = 5.0000000000000009; both fell into the higher class (review 26).
TEST(DistanceClass, ACarExactlyOnABoundaryIsInTheLowerClass) {
  const RssParams p;
  EXPECT_EQ(distance_class(car("f", 9.05, 20.0), car("r", 0.0, 20.0), p), 1);    // 5 + 4.05
  EXPECT_EQ(distance_class(car("f", 9.0500001, 20.0), car("r", 0.0, 20.0), p), 2);
  EXPECT_EQ(distance_class(car("f", 8.3, 0.0), car("r", 3.3, 0.0), p), 0);        // loc12 = len12 = 5
  EXPECT_EQ(distance_class(car("f", 4.7, 0.0, 4.3), car("r", 0.0, 0.0, 5.1), p), 0);  // len12 = 4.7
  // v_r = 8, v_f = 0: 0.8 + 0.025 + 8.5^2 / 10 = 8.05, so 13.05 is the boundary; also from behind
  EXPECT_EQ(distance_class(car("f", 13.05, 0.0), car("r", 0.0, 8.0), p), 1);
  EXPECT_EQ(distance_class(car("r", 0.0, 8.0), car("f", 13.05, 0.0), p), -1);
  // Every integer speed pair 0..40 m/s with rss > 0 (861 pairs), the front car at the boundary's decimal
  // value: with the defaults each term of eq. 7 has at most 3 decimals (v 0.1, 0.025, (v + 0.5)^2 / 10,
  // v^2 / 10), so rounding to 1e-3 m gives it exactly.
  int pairs = 0, off = 0;
  for (int vr = 0; vr <= 40; ++vr)
    for (int vf = 0; vf <= 40; ++vf) {
      const double rss = rss_distance(vf, vr, p);
      if (rss <= 0.0) continue;
      ++pairs;
      const double bound = std::round((5.0 + rss) * 1e3) / 1e3;
      off += distance_class(car("f", bound, vf), car("r", 0.0, vr), p) != 1;
      off += distance_class(car("f", bound + 1e-6, vf), car("r", 0.0, vr), p) != 2;
    }
  EXPECT_EQ(pairs, 861);
  EXPECT_EQ(off, 0);
}

// Eq. 7 assumes driving forward: a rear car reversing away at -20 m/s came out within the RSS distance of a
// car 25 m ahead ((v_r + rho a)^2 = 19.5^2). The library refuses v < 0, as `lgl reason` does.
TEST(DistanceClass, NegativeSpeedsAreRefused) {
  EXPECT_THROW(select_cars({car("ego", 0.0, -20.0), car("f", 30.0, 0.0)}, 1), std::invalid_argument);
  EXPECT_THROW(make_snapshot({car("ego", 0.0, 10.0), car("f", 30.0, -0.1)}, 1, RssParams{}), std::invalid_argument);
  EXPECT_NO_THROW(select_cars({car("ego", 0.0, 0.0), car("f", 30.0, 100.0)}, 1));
}

TEST(DistanceClass, BoundariesBehindUseTheOtherCarAsFront) {
  const RssParams p;
  // c1 behind c2: D(c1, c2) = -D(c2, c1), with rss(front = c2, rear = c1).
  // c1 at 30 m/s behind c2 at 20 m/s: rss = 56.05, so -1 up to 5 + 56.05 = 61.05 behind.
  const Car front = car("f", 0.0, 20.0);
  const double rss = rss_distance(20.0, 30.0, p);
  ASSERT_NEAR(rss, 56.05, 1e-12);
  EXPECT_EQ(distance_class(car("r", -5.0, 30.0), front, p), 0);          // exactly len12 behind
  EXPECT_EQ(distance_class(car("r", down(-5.0), 30.0), front, p), -1);
  EXPECT_EQ(distance_class(car("r", -40.0, 30.0), front, p), -1);
  EXPECT_EQ(distance_class(car("r", -(5.0 + rss), 30.0), front, p), -1);
  EXPECT_EQ(distance_class(car("r", down(-(5.0 + rss)), 30.0), front, p), -2);
  // The same geometry seen from ahead: the fast car in front needs no RSS gap (clipped 0), so
  // class 1 is empty and anything beyond len12 is 2.
  EXPECT_EQ(distance_class(car("r", 5.0, 30.0), front, p), 0);
  EXPECT_EQ(distance_class(car("r", up(5.0), 30.0), front, p), 2);
}

TEST(DistanceClass, AverageLengthOfUnequalCars) {
  const RssParams p;
  // lengths 4 and 10: len12 = 7; v = 0 -> rss = 0.05.
  EXPECT_EQ(distance_class(car("a", 7.0, 0.0, 4.0), car("b", 0.0, 0.0, 10.0), p), 0);
  EXPECT_EQ(distance_class(car("a", 7.01, 0.0, 4.0), car("b", 0.0, 0.0, 10.0), p), 1);
  EXPECT_EQ(distance_class(car("a", 7.06, 0.0, 4.0), car("b", 0.0, 0.0, 10.0), p), 2);
  EXPECT_EQ(distance_class(car("a", -7.06, 0.0, 4.0), car("b", 0.0, 0.0, 10.0), p), -2);
}

// Independent oracle written from the spec's definition, checked on random pairs, plus
// antisymmetry D(c1, c2) = -D(c2, c1).
TEST(DistanceClass, AntisymmetricAndMatchesSpecOnRandomCars) {
  std::mt19937 rng(12345);
  std::uniform_real_distribution<double> pos(-60.0, 60.0), speed(0.0, 40.0), len(3.0, 12.0);
  RssParams p;
  auto oracle = [&](const Car& a, const Car& b) {
    auto ahead = [&](const Car& f, const Car& r) {
      const double loc = f.s - r.s, l = (f.length + r.length) / 2.0;
      double rss = r.v * p.rho + p.a_accel * p.rho * p.rho / 2.0 +
                   (r.v + p.rho * p.a_accel) * (r.v + p.rho * p.a_accel) / (2.0 * p.a_brake_min) -
                   f.v * f.v / (2.0 * p.a_brake_max);
      if (rss < 0.0) rss = 0.0;
      return loc <= l ? 0 : (loc <= l + rss ? 1 : 2);
    };
    return a.s - b.s >= 0.0 ? ahead(a, b) : -ahead(b, a);
  };
  int counts[5] = {0, 0, 0, 0, 0};
  for (int k = 0; k < 20000; ++k) {
    const Car a = car("a", pos(rng), speed(rng), len(rng));
    const Car b = car("b", k % 50 == 0 ? a.s : pos(rng), speed(rng), len(rng));
    const int d = distance_class(a, b, p);
    ASSERT_EQ(d, -distance_class(b, a, p)) << "s " << a.s << " " << b.s;
    ASSERT_EQ(d, oracle(a, b));
    ++counts[d + 2];
  }
  for (int c : counts) EXPECT_GT(c, 100);  // every class is exercised
}

TEST(SelectCars, CrowdedSceneRangesTiesAndOrder) {
  // Ego on lane 1 of 3 at s = 100.
  std::vector<Car> cars = {
      car("a0_far", 250.0001, 20, 5, 0),  // lane 0 ahead just beyond 150 m
      car("a0_150", 250.0, 20, 5, 0),     // lane 0 ahead at exactly 150 m: included
      car("b0_30", 70.0, 20, 5, 0),       // lane 0 behind at exactly 30 m: included
      car("b0_far", 40.0, 20, 5, 0),
      car("a1_400", 400.0, 20, 5, 1),     // ego lane ahead beyond 150 m: included (any distance)
      car("a1_500", 500.0, 20, 5, 1),
      car("t1", 90.0, 20, 5, 1),          // ego lane behind, tie at 10 m: the earlier one wins
      car("t2", 90.0, 21, 5, 1),
      car("ego", 100.0, 25, 5, 1),
      car("a2_same_s", 100.0, 20, 5, 2),  // s == ego.s counts as ahead
      car("a2_120", 120.0, 20, 5, 2),
      car("b2_out", 69.999, 20, 5, 2),    // behind beyond 30 m: excluded
  };
  const std::vector<Car> sel = select_cars(cars, 3);
  std::vector<std::string> ids;
  for (const Car& c : sel) ids.push_back(c.id);
  EXPECT_EQ(ids, (std::vector<std::string>{"ego", "a0_150", "b0_30", "a1_400", "t1", "a2_same_s"}));
  EXPECT_LE(sel.size(), 1u + 2u * 3u);
}

TEST(SelectCars, AheadOfEgoLaneOnlyNearestAndEmptyLanes) {
  std::vector<Car> cars = {car("ego", 0.0, 25, 5, 0), car("far", 1000.0, 20, 5, 0), car("other", 151.0, 20, 5, 1),
                           car("behind", -30.0, 20, 5, 1), car("ahead_tie_a", 10.0, 20, 5, 1)};
  const std::vector<Car> sel = select_cars(cars, 2);
  std::vector<std::string> ids;
  for (const Car& c : sel) ids.push_back(c.id);
  EXPECT_EQ(ids, (std::vector<std::string>{"ego", "far", "ahead_tie_a", "behind"}));
}

TEST(SelectCars, RejectsBadInput) {
  EXPECT_THROW(select_cars({car("a", 0, 0)}, 2), std::invalid_argument);                          // no ego
  EXPECT_THROW(select_cars({car("ego", 0, 0), car("ego", 1, 0)}, 2), std::invalid_argument);      // duplicate
  EXPECT_THROW(select_cars({car("ego", 0, 0, 5, 2)}, 2), std::invalid_argument);                  // lane
  EXPECT_THROW(select_cars({car("ego", std::nan(""), 0)}, 2), std::invalid_argument);             // NaN
  try {  // a newline in an id ended the comment line of --print-program's legend
    select_cars({car("ego", 0, 0), car("a\n#false.", 10, 0)}, 2);
    ADD_FAILURE() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "car id \"a\\n#false.\": control characters are not allowed");
  }
  try {
    select_cars({car("ego", 0, 0), car("b", 10, 0), car("a", 20, 1), car("b", 30, 1)}, 2);
    ADD_FAILURE() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "duplicate car id 'b'");
  }
}

TEST(Snapshot, ClassesOfSelectedCarsAreAntisymmetric) {
  const std::vector<Car> sel = {car("ego", 0.0, 25, 5, 1), car("f", 8.0, 25, 5, 1), car("r", -20.0, 25, 5, 0)};
  const Scenario sc = make_snapshot(sel, 3, RssParams{});
  EXPECT_NO_THROW(validate(sc));
  ASSERT_EQ(sc.states.size(), 1u);
  EXPECT_EQ(sc.states[0].d(1, 0), 1);   // 8 m ahead, within 5 + 5.05
  EXPECT_EQ(sc.states[0].d(0, 1), -1);
  EXPECT_EQ(sc.states[0].d(2, 0), -2);  // 20 m behind > 10.05
  EXPECT_EQ(sc.states[0].d(1, 2), 2);
}
