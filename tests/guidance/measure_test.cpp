#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "area_helpers.hpp"
#include "lgl/guidance/measure.hpp"

using namespace lgl;
using namespace lgl::guidance;
using htsl::Car;

namespace {

GuidanceArea area_of(const std::vector<Car>& cars, const std::vector<int>& d, int ego_lane, double origin = 0.0,
                     GuidanceParams p = {}) {
  return guidance_test::area_from_classes(cars, d, ego_lane, origin, p);
}

// Oracle of the time integral: midpoint rule in absolute time with many steps, on the speed nodes and weights of
// for_each_speed_node, using only GuidanceArea::interval.
double brute_measure(const GuidanceArea& a, const GuidanceArea& b, int t_steps = 20000) {
  const double l = std::min(a.l_max(), b.l_max()) - std::max(a.l_min(), b.l_min());
  if (l <= 0.0) return 0.0;
  const double t0 = std::max(a.origin_time() + a.params().t_min, b.origin_time() + b.params().t_min);
  const double t1 = std::min(a.origin_time() + a.params().t_max, b.origin_time() + b.params().t_max);
  if (t1 <= t0) return 0.0;
  const double v0 = std::max(a.params().v_min, b.params().v_min);
  const double v1 = std::min(a.params().v_max, b.params().v_max);
  const double dt = (t1 - t0) / t_steps;
  double total = 0.0;
  for_each_speed_node(v0, v1, std::min(a.params().measure_dv, b.params().measure_dv), [&](double v, double weight) {
    double inner = 0.0;
    for (int i = 0; i < t_steps; ++i) {
      const double t = t0 + (i + 0.5) * dt;
      const SInterval ia = a.interval(t - a.origin_time(), v), ib = b.interval(t - b.origin_time(), v);
      inner += std::max(0.0, std::min(ia.hi, ib.hi) - std::max(ia.lo, ib.lo)) * dt;
    }
    total += weight * inner;
  });
  return l * total;
}

// Independent oracle of the whole volume: midpoint rule in absolute time and in speed.
double dense_measure(const GuidanceArea& a, const GuidanceArea& b, int t_steps, int v_steps) {
  const double l = std::min(a.l_max(), b.l_max()) - std::max(a.l_min(), b.l_min());
  const double t0 = std::max(a.origin_time() + a.params().t_min, b.origin_time() + b.params().t_min);
  const double t1 = std::min(a.origin_time() + a.params().t_max, b.origin_time() + b.params().t_max);
  const double v0 = std::max(a.params().v_min, b.params().v_min);
  const double v1 = std::min(a.params().v_max, b.params().v_max);
  if (l <= 0.0 || t1 <= t0 || v1 <= v0) return 0.0;
  const double dt = (t1 - t0) / t_steps, dv = (v1 - v0) / v_steps;
  double total = 0.0;
  for (int j = 0; j < v_steps; ++j)
    for (int i = 0; i < t_steps; ++i) {
      const double v = v0 + (j + 0.5) * dv, t = t0 + (i + 0.5) * dt;
      const SInterval ia = a.interval(t - a.origin_time(), v), ib = b.interval(t - b.origin_time(), v);
      total += std::max(0.0, std::min(ia.hi, ib.hi) - std::max(ia.lo, ib.lo));
    }
  return l * total * dt * dv;
}

const Car kEgo{"ego", 1, 0.0, 25.0, 5.0};

std::vector<Car> random_cars(std::mt19937_64& rng, int others, std::vector<int>& d) {
  std::uniform_real_distribution<double> pos(-30.0, 110.0), speed(15.0, 32.0);
  std::uniform_int_distribution<int> cls(-2, 2), lane(0, 3);
  std::uniform_real_distribution<double> ego_s(20.0, 90.0), ego_v(15.0, 30.0);
  std::vector<Car> cars{kEgo};
  d.clear();
  // Most random classes contradict each other (empty areas); take the classes the cars would have
  // at tau = 2 s with the ego at a random (s, v) instead, so the area holds that point.
  const Car ego_at{"ego", kEgo.lane, ego_s(rng), ego_v(rng), kEgo.length};
  const bool consistent = std::uniform_int_distribution<int>(0, 3)(rng) != 0;
  for (int i = 0; i < others; ++i) {
    Car c{std::string("c") + std::to_string(i), lane(rng), pos(rng), speed(rng), 5.0};
    const Car moved{c.id, c.lane, c.s + 2.0 * c.v, c.v, c.length};
    d.push_back(consistent ? htsl::distance_class(moved, ego_at, htsl::RssParams{}) : cls(rng));
    cars.push_back(c);
  }
  return cars;
}

}  // namespace

TEST(GuidanceMeasure, UnconstrainedAreaHasTheHandComputedVolume) {
  // Only the reach bounds: |S(t)| = 40 t, ∫_1^4 40 t dt = 300 m*s, times 15 m/s (v range, the
  // trapezoid rule is exact for a v-independent integrand) times 1 m (L band) = 4500.
  const GuidanceArea g = area_of({kEgo}, {}, 1);
  EXPECT_NEAR(measure(g), 4500.0, 1e-9);
}

TEST(GuidanceMeasure, ClassTwoAheadMatchesAHandIntegral) {
  // Car ahead at class 2, v = 30 only (degenerate speed range is not allowed; use [29, 30] and
  // check against the closed form of the trapezoid rule on 2 nodes).
  GuidanceParams p;
  p.v_min = 29.0;
  p.v_max = 30.0;
  p.extend_to_slow_ego = false;  // the ego (25 m/s) is below 29 + 5
  p.measure_dv = 1.0;  // nodes 29 and 30
  p.reach_speed_max = 200.0;
  const Car a{"a", 1, 100.0, 20.0, 5.0};
  const GuidanceArea g = area_of({kEgo, a}, {2}, 1, 0.0, p);
  // |S(t, v)| = 100 + 20 t - 5 - rss(20, v) - 0, positive on [1, 4]; ∫_1^4 = 3 (95 - rss) + 150.
  const htsl::RssParams rss;
  const double i29 = 3.0 * (95.0 - htsl::rss_distance(20.0, 29.0, rss)) + 150.0;
  const double i30 = 3.0 * (95.0 - htsl::rss_distance(20.0, 30.0, rss)) + 150.0;
  EXPECT_NEAR(measure(g), 0.5 * (i29 + i30) * 1.0, 1e-9);
}

TEST(GuidanceMeasure, MatchesBruteForceOnRandomAreas) {
  std::mt19937_64 rng(11);
  int nonzero = 0;
  for (int trial = 0; trial < 30; ++trial) {
    std::vector<int> da, db;
    const auto cars_a = random_cars(rng, 1 + trial % 5, da);
    const auto cars_b = random_cars(rng, 1 + trial % 3, db);
    const GuidanceArea a = area_of(cars_a, da, 1);
    const GuidanceArea b = area_of(cars_b, db, 1, 0.7);  // a later cycle: shifted time window
    for (const auto& [x, y] : {std::pair{&a, &a}, std::pair{&a, &b}}) {
      const double exact = measure(*x, *y);
      const double brute = brute_measure(*x, *y);
      EXPECT_NEAR(exact, brute, 1e-3 * std::max(1.0, brute)) << "trial " << trial;
      if (exact > 0.0) ++nonzero;
    }
  }
  EXPECT_GT(nonzero, 10);
}

// Review 29: with speed nodes spread over each pair's own speed range, the same set measured differently with
// different partners. The same S1 over the same cars, once with a slow ego (speeds from 0) and once with a fast
// one (15..30 m/s): the second is the first above 15 m/s, and the first has room only for v in about
// (15.5, 18.5). Before, mu(fast) = 7.47 > mu(slow) = 2.44 (the dense integral: 6.15 for both), and with the car
// ahead 2 m closer the slow ego's area was empty and the fast one's not.
TEST(GuidanceMeasure, OneSpeedGridForEveryArea) {
  const htsl::RssParams rss;
  auto area = [&](double ego_v, double front_s) {
    const std::vector<Car> cars{{"ego", 1, 0.0, ego_v, 5.0}, {"front", 0, front_s, 18.0, 5.0}, {"rear", 2, 0.0, 16.0, 5.0}};
    htsl::LogicalState s1;
    s1.lane = {1, 0, 2};
    s1.dist.assign(9, 0);
    s1.set_d(1, 0, 2);
    s1.set_d(2, 0, -2);
    const std::vector<std::string> ids{"ego", "front", "rear"};
    return compute_area(cars, ids, s1, 0.0, rss, GuidanceParams{});
  };
  for (double front_s : {7.0, 5.0}) {
    const GuidanceArea slow = area(3.0, front_s), fast = area(25.0, front_s);
    ASSERT_EQ(slow.params().v_min, 0.0);
    ASSERT_EQ(fast.params().v_min, 15.0);
    const double dense = dense_measure(slow, slow, 600, 6000);
    EXPECT_GT(dense, 1.0);
    EXPECT_EQ(slow.empty(), fast.empty()) << front_s;
    EXPECT_FALSE(slow.empty()) << front_s;
    EXPECT_NEAR(measure(slow), measure(fast), 1e-9 * measure(slow)) << front_s;  // no room below 15 m/s
    EXPECT_NEAR(measure(slow, fast), measure(fast), 1e-9 * measure(fast)) << front_s;
    EXPECT_LE(measure(slow, fast), measure(slow) * (1.0 + 1e-12)) << front_s;
    // On a band this narrow the trapezoid on 1 m/s nodes overestimates the tent-shaped integrand: 7.47 / 2.25
    // against the dense 6.15 / 1.35; the same for every area, which is what U_cons compares.
    EXPECT_GT(measure(slow), dense) << front_s;
  }
  // Random pairs of a slow and a fast ego's areas: against the dense integral in time and speed, and bounded.
  std::mt19937_64 rng(17);
  int nonzero = 0;
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<int> da, db;
    auto cars_a = random_cars(rng, 1 + trial % 4, da);
    const auto cars_b = random_cars(rng, 1 + trial % 3, db);
    cars_a[0].v = static_cast<double>(trial % 8);  // 0..7 m/s: speeds from 0 (integer ends: on the grid)
    const GuidanceArea a = area_of(cars_a, da, 1), b = area_of(cars_b, db, 1, 0.3);
    ASSERT_LT(a.params().v_min, 15.0);
    for (const auto& [x, y] : {std::pair{&a, &a}, std::pair{&a, &b}, std::pair{&b, &b}}) {
      const double exact = measure(*x, *y), dense = dense_measure(*x, *y, 300, 600);
      EXPECT_NEAR(exact, dense, 0.05 * dense + 0.5) << "trial " << trial;
      EXPECT_NEAR(exact, brute_measure(*x, *y, 4000), 1e-3 * std::max(1.0, exact)) << "trial " << trial;
      if (exact > 0.0) ++nonzero;
    }
    EXPECT_LE(measure(a, b), std::min(measure(a), measure(b)) * (1.0 + 1e-12) + 1e-9) << "trial " << trial;
  }
  EXPECT_GT(nonzero, 10);
}

// The speed nodes by hand: both ends and every multiple of dv between, trapezoid weights summing to the range.
TEST(GuidanceMeasure, SpeedNodesAreTheEndsAndTheMultiplesBetween) {
  auto nodes = [](double lo, double hi, double dv) {
    std::vector<std::pair<double, double>> out;
    for_each_speed_node(lo, hi, dv, [&](double v, double w) { out.emplace_back(v, w); });
    return out;
  };
  const auto paper = nodes(15.0, 30.0, 1.0);
  ASSERT_EQ(paper.size(), 16u);
  for (std::size_t i = 0; i < 16; ++i) {
    EXPECT_EQ(paper[i].first, 15.0 + static_cast<double>(i));
    EXPECT_EQ(paper[i].second, i == 0 || i == 15 ? 0.5 : 1.0);
  }
  const auto odd = nodes(0.3, 2.7, 1.0);
  ASSERT_EQ(odd.size(), 4u);
  EXPECT_EQ(odd[1].first, 1.0);
  EXPECT_EQ(odd[2].first, 2.0);
  EXPECT_NEAR(odd[0].second + odd[1].second + odd[2].second + odd[3].second, 2.4, 1e-12);
  EXPECT_NEAR(odd[0].second, 0.35, 1e-12);  // (1 - 0.3) / 2
  // No usable step: the two ends. Speeds past where multiples of dv are representable: it ends (review 31: hung).
  EXPECT_EQ(nodes(15.0, 30.0, 0.0).size(), 2u);
  EXPECT_EQ(nodes(15.0, 30.0, std::nan("")).size(), 2u);
  EXPECT_EQ(nodes(15.0, 30.0, -1.0).size(), 2u);
  EXPECT_LE(nodes(1e16, 1e16 + 100.0, 1.0).size(), 102u);
  // validate counts the nodes over [0, v_max], where a slow ego's area reaches: 0.0015 m/s gives 20,000 there
  // (review 31: valid for 15..30 m/s, it made compute_area throw at 10 m/s).
  GuidanceParams fine;
  fine.measure_dv = 0.0015;
  EXPECT_THROW(validate(fine), std::invalid_argument);
  fine.measure_dv = 0.003;
  EXPECT_NO_THROW(validate(fine));
}

TEST(GuidanceMeasure, SelfIntersectionIsTheMeasureAndEmptyAreasHaveNone) {
  std::mt19937_64 rng(3);
  for (int trial = 0; trial < 50; ++trial) {
    std::vector<int> d;
    const auto cars = random_cars(rng, 1 + trial % 6, d);
    const GuidanceArea g = area_of(cars, d, 1);
    const GuidanceArea same = area_of(cars, d, 1);
    EXPECT_DOUBLE_EQ(measure(g, same), measure(g));
    if (g.empty()) EXPECT_EQ(measure(g), 0.0);
    else EXPECT_GT(measure(g), 0.0);
  }
}

TEST(GuidanceMeasure, SymmetricZeroAcrossLanesAndMonotone) {
  std::mt19937_64 rng(5);
  for (int trial = 0; trial < 40; ++trial) {
    std::vector<int> da, dh;
    const auto cars = random_cars(rng, 4, da);
    const auto cars_h = random_cars(rng, 2, dh);
    const GuidanceArea a = area_of(cars, da, 1);
    const GuidanceArea h = area_of(cars_h, dh, 1, 0.4);
    const double ah = measure(a, h);
    EXPECT_NEAR(ah, measure(h, a), 1e-9 * std::max(1.0, ah));
    EXPECT_LE(ah, measure(a) + 1e-9);
    EXPECT_LE(ah, measure(h) + 1e-9);
    // Dropping constraining cars can only enlarge the area, and so its intersection with h.
    const std::vector<Car> fewer(cars.begin(), cars.begin() + 3);
    const std::vector<int> d_fewer(da.begin(), da.begin() + 2);
    const GuidanceArea bigger = area_of(fewer, d_fewer, 1);
    EXPECT_LE(ah, measure(bigger, h) + 1e-9);
    EXPECT_LE(measure(a), measure(bigger) + 1e-9);
    // A different target lane: disjoint L bands.
    const GuidanceArea other_lane = area_of(cars, da, 2);
    EXPECT_EQ(measure(a, other_lane), 0.0);
  }
}

TEST(GuidanceMeasure, DisjointTimeWindowsHaveNoIntersection) {
  const GuidanceArea a = area_of({kEgo}, {}, 1, 0.0);
  const GuidanceArea late = area_of({kEgo}, {}, 1, 10.0);  // covers [11, 14] s vs [1, 4] s
  EXPECT_EQ(measure(a, late), 0.0);
  EXPECT_GT(measure(late), 0.0);
}
