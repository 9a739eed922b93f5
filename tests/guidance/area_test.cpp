#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

#include "area_helpers.hpp"
#include "lgl/guidance/area.hpp"

using namespace lgl;
using namespace lgl::guidance;
using htsl::Car;
using htsl::LogicalState;

namespace {

using guidance_test::ids_of;
using guidance_test::make_s1;

GuidanceParams wide_reach() {
  GuidanceParams p;
  p.reach_speed_max = 200.0;  // so that hand-computed cases see only the cars' bounds
  return p;
}

GuidanceArea area_of(const std::vector<Car>& cars, const std::vector<int>& d, int ego_lane = 0,
                     GuidanceParams p = wide_reach()) {
  return guidance_test::area_from_classes(cars, d, ego_lane, 0.0, p);
}

const Car kEgo{"ego", 0, 0.0, 25.0, 5.0};

}  // namespace

TEST(GuidanceArea, CarAheadClass2GivesUpperBoundBehindRssAtEveryTime) {
  const std::vector<Car> cars{kEgo, {"a", 0, 50.0, 20.0, 5.0}};
  const GuidanceArea g = area_of(cars, {2});
  // tau = 2, v = 25: s_a(2) = 90; rss(front 20, rear 25) = 2.5 + 0.025 + 65.025 - 40 = 27.55.
  SInterval iv = g.interval(2.0, 25.0);
  EXPECT_NEAR(iv.hi, 90.0 - 5.0 - 27.55, 1e-9);
  EXPECT_NEAR(iv.lo, 0.0, 1e-12);  // reach: no reversing
  // tau = 1, v = 30: s_a(1) = 70; rss(20, 30) = 3 + 0.025 + 93.025 - 40 = 56.05.
  iv = g.interval(1.0, 30.0);
  EXPECT_NEAR(iv.hi, 70.0 - 5.0 - 56.05, 1e-9);
  // tau = 4, v = 15: rss(20, 15) = 1.5 + 0.025 + 24.025 - 40 < 0 -> 0.
  EXPECT_NEAR(g.interval(4.0, 15.0).hi, 130.0 - 5.0, 1e-9);
  EXPECT_FALSE(g.empty());
  EXPECT_EQ(g.lane(), 0);
}

TEST(GuidanceArea, CarAheadClass1GivesBandBetweenLengthAndRss) {
  const std::vector<Car> cars{kEgo, {"a", 1, 50.0, 20.0, 4.0}};
  const GuidanceArea g = area_of(cars, {1});
  // len12 = 4.5; tau = 2, v = 25: [90 - 4.5 - 27.55, 90 - 4.5].
  const SInterval iv = g.interval(2.0, 25.0);
  EXPECT_NEAR(iv.lo, 85.5 - 27.55, 1e-9);
  EXPECT_NEAR(iv.hi, 85.5, 1e-9);
}

TEST(GuidanceArea, Class0IsTheOverlapOnBothSides) {
  const std::vector<Car> cars{kEgo, {"a", 1, 3.0, 26.0, 5.0}};
  const GuidanceArea g = area_of(cars, {0});
  const SInterval iv = g.interval(1.5, 20.0);
  EXPECT_NEAR(iv.lo, 3.0 + 39.0 - 5.0, 1e-9);
  EXPECT_NEAR(iv.hi, 3.0 + 39.0 + 5.0, 1e-9);
}

TEST(GuidanceArea, RearCarClassMinus2GivesLowerBoundAheadOfItsRss) {
  const std::vector<Car> cars{kEgo, {"b", 0, -20.0, 30.0, 5.0}};
  const GuidanceArea g = area_of(cars, {-2});
  // tau = 2, v = 25: s_b(2) = 40; rss(front = ego 25, rear = b 30) = 33.55 (prototype §3.2 example).
  const SInterval iv = g.interval(2.0, 25.0);
  EXPECT_NEAR(iv.lo, 40.0 + 5.0 + 33.55, 1e-9);
  EXPECT_NEAR(iv.hi, 0.0 + 200.0 * 2.0, 1e-9);
  // Class -1: between the length and the RSS distance ahead of b.
  const GuidanceArea g1 = area_of(cars, {-1});
  const SInterval iv1 = g1.interval(2.0, 25.0);
  EXPECT_NEAR(iv1.lo, 45.0, 1e-9);
  EXPECT_NEAR(iv1.hi, 45.0 + 33.55, 1e-9);
}

TEST(GuidanceArea, SeveralCarsIntersectAndCarsOnEveryLaneConstrain) {
  // a ahead on lane 2 (two lanes away from the target lane 0) at class 2, b behind on lane 1 at -2.
  const std::vector<Car> cars{kEgo, {"a", 2, 120.0, 20.0, 5.0}, {"b", 1, -20.0, 30.0, 5.0}};
  const GuidanceArea g = area_of(cars, {2, -2});
  const SInterval iv = g.interval(2.0, 25.0);
  EXPECT_NEAR(iv.lo, 78.55, 1e-9);           // from b
  EXPECT_NEAR(iv.hi, 160.0 - 5.0 - 27.55, 1e-9);  // from a, although a is on another lane
  EXPECT_EQ(g.bounds().size(), 4u);          // two reach bounds + one per car
}

TEST(GuidanceArea, ReachBoundsTheUnconstrainedSide) {
  GuidanceParams p;  // defaults: reach speeds 0 .. 40 m/s
  const std::vector<Car> cars{{"ego", 1, 10.0, 25.0, 5.0}};
  const GuidanceArea g = area_of(cars, {}, 1, p);
  const SInterval iv = g.interval(3.0, 20.0);
  EXPECT_NEAR(iv.lo, 10.0, 1e-12);
  EXPECT_NEAR(iv.hi, 10.0 + 120.0, 1e-12);
  EXPECT_NEAR(g.l_min(), 3.5, 1e-12);
  EXPECT_NEAR(g.l_max(), 4.5, 1e-12);
}

TEST(GuidanceArea, SqueezedBetweenFrontAndRearIsEmpty) {
  // For all tau in [1, 4], v in [15, 30]: upper - lower <= 20 - rss(20, v) - rss(v, 30) < 0
  // (the two RSS terms add up to at least 58 m), so the candidate is discarded.
  const std::vector<Car> cars{kEgo, {"a", 0, 30.0, 20.0, 5.0}, {"b", 1, -10.0, 30.0, 5.0}};
  const GuidanceArea g = area_of(cars, {2, -2});
  EXPECT_TRUE(g.empty());
  for (double v = 15.0; v <= 30.0; v += 0.5) {
    EXPECT_FALSE(g.feasible_times(v).has_value()) << v;
    for (double t = 1.0; t <= 4.0; t += 0.25) EXPECT_TRUE(g.interval(t, v).empty()) << t << " " << v;
  }
}

TEST(GuidanceArea, FeasibleTimesMatchAScanOfTheIntervals) {
  // a slow car ahead at class 1 the ego must stay close behind of, a fast car behind at -2:
  // the lower bound from b catches up with the upper bound from a at some tau.
  const std::vector<Car> cars{kEgo, {"a", 0, 60.0, 22.0, 5.0}, {"b", 1, -5.0, 28.0, 5.0}};
  const GuidanceArea g = area_of(cars, {1, -2});
  int checked = 0;
  for (double v = 15.0; v <= 30.0; v += 1.0) {
    const auto ft = g.feasible_times(v);
    for (double t = 1.0; t <= 4.0; t += 1e-3) {
      const bool wide = g.interval(t, v).length() > g.params().min_width;
      const bool in = ft && t > ft->lo && t < ft->hi;
      if (ft && (std::abs(t - ft->lo) < 1e-6 || std::abs(t - ft->hi) < 1e-6)) continue;
      EXPECT_EQ(wide, in) << "t=" << t << " v=" << v;
      ++checked;
    }
  }
  EXPECT_GT(checked, 40000);
  EXPECT_FALSE(g.empty());
}

// Oracle: a point (tau, s, v) is in the area iff, with every car moved at constant speed to tau and the
// ego placed at (s, v), htsl::distance_class gives back S1's class for every car; with a class window w
// (GuidanceParams::min_class_window) class -1 (1) also takes the points of class -2 (2) whose bumper gap to
// the car is at most w.
bool in_class_window(const Car& car, const Car& ego, int d, double w, const htsl::RssParams& rss) {
  const int actual = htsl::distance_class(car, ego, rss);
  if (actual == d) return true;
  const double len12 = 0.5 * (car.length + ego.length);
  if (d == -1 && actual == -2) return ego.s - car.s - len12 <= w;
  if (d == 1 && actual == 2) return car.s - ego.s - len12 <= w;
  return false;
}

void expect_contains_matches_classes(double window) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> pos(-40.0, 120.0), speed(15.0, 32.0), len(4.0, 6.0);
  std::uniform_int_distribution<int> cls(-2, 2), lane(0, 3);
  std::uniform_real_distribution<double> tau_d(1.0, 4.0), v_d(15.0, 30.0), s_d(-50.0, 250.0);
  const htsl::RssParams rss;
  GuidanceParams p = wide_reach();
  p.min_class_window = window;
  int inside = 0, outside = 0, widened = 0;
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<Car> cars{{"ego", lane(rng), 0.0, speed(rng), 5.0}};
    std::vector<int> d;
    const int others = 1 + trial % 4;
    for (int i = 0; i < others; ++i) {
      cars.push_back({std::string("c") + std::to_string(i), lane(rng), pos(rng), speed(rng), len(rng)});
      d.push_back(cls(rng));
    }
    const GuidanceArea g = area_of(cars, d, cars[0].lane, p);
    for (int k = 0; k < 300; ++k) {
      const double tau = tau_d(rng), v = v_d(rng), s = s_d(rng);
      bool expected = s >= cars[0].s && s <= cars[0].s + 200.0 * tau;  // reach (wide_reach)
      bool near_boundary = false, exact = true;
      for (int i = 0; i < others; ++i) {
        const Car& c = cars[i + 1];
        const Car moved{c.id, c.lane, c.s + c.v * tau, c.v, c.length};
        const Car ego_at{"ego", cars[0].lane, s, v, cars[0].length};
        const bool in = in_class_window(moved, ego_at, d[i], window, rss);
        if (!in) expected = false;
        if (in && htsl::distance_class(moved, ego_at, rss) != d[i]) exact = false;
        // Skip points within 1e-6 m of a boundary (the area is the closure).
        for (double eps : {-1e-6, 1e-6}) {
          const Car shifted{"ego", cars[0].lane, s + eps, v, cars[0].length};
          if (in_class_window(moved, shifted, d[i], window, rss) != in) near_boundary = true;
        }
      }
      if (near_boundary) continue;
      const double l = g.l_center();
      EXPECT_EQ(g.contains(tau, s, l, v), expected) << "trial " << trial << " tau " << tau << " s " << s << " v " << v;
      (expected ? inside : outside)++;
      if (expected && !exact) ++widened;
      EXPECT_FALSE(g.contains(tau, s, l + 1.0, v));  // outside the L band
    }
  }
  EXPECT_GT(inside, 500);
  EXPECT_GT(outside, 500);
  if (window > 0.0) EXPECT_GT(widened, 50);  // the window is exercised
  else EXPECT_EQ(widened, 0);
}

TEST(GuidanceArea, ContainsAgreesWithTheDistanceClassesOfThePredictedCars) {
  expect_contains_matches_classes(0.0);  // Def. 2 exactly
  expect_contains_matches_classes(GuidanceParams{}.min_class_window);
}

TEST(GuidanceArea, ClassOneWindowsHaveAMinimumLength) {
  // The ego (25 m/s target speeds) just ahead of a car at 20 m/s, class -1: rss(front = ego at 25,
  // rear = 20) = 2 + 0.025 + 20.5^2 / 10 - 62.5 < 0, so Def. 2's window is empty; with the 10 m window the
  // ego may be 0..10 m (bumper to bumper) ahead of it. At tau = 2: s_c = 60 + 40 = 100, len12 = 5.
  const std::vector<Car> behind{kEgo, {"b", 0, 60.0, 20.0, 5.0}};
  EXPECT_NEAR(area_of(behind, {-1}).interval(2.0, 25.0).lo, 105.0, 1e-9);
  EXPECT_NEAR(area_of(behind, {-1}).interval(2.0, 25.0).hi, 115.0, 1e-9);
  GuidanceParams def2 = wide_reach();
  def2.min_class_window = 0.0;
  EXPECT_NEAR(area_of(behind, {-1}, 0, def2).interval(2.0, 25.0).length(), 0.0, 1e-9);
  // Class 1 behind a faster car (30 m/s, 50 m ahead): rss(front 30, rear 25) = 2.5 + 0.025 + 65.025 - 90 < 0.
  // At tau = 2: s_c = 110: s in [110 - 5 - 10, 110 - 5].
  const std::vector<Car> ahead{kEgo, {"a", 0, 50.0, 30.0, 5.0}};
  EXPECT_NEAR(area_of(ahead, {1}).interval(2.0, 25.0).lo, 95.0, 1e-9);
  EXPECT_NEAR(area_of(ahead, {1}).interval(2.0, 25.0).hi, 105.0, 1e-9);
  // Where the RSS distance is longer, it is the window: rss(front 20, rear 30) = 3 + 0.025 + 93.025 - 40
  // = 56.05 behind a car at 20 m/s, 50 m ahead: at tau = 2, s in [90 - 5 - 56.05, 90 - 5].
  const std::vector<Car> slower{kEgo, {"s", 0, 50.0, 20.0, 5.0}};
  EXPECT_NEAR(area_of(slower, {1}).interval(2.0, 30.0).lo, 90.0 - 5.0 - 56.05, 1e-9);
}

TEST(GuidanceArea, OutsideTheTimeOrSpeedRangeIsNotInTheArea) {
  const std::vector<Car> cars{kEgo};
  const GuidanceArea g = area_of(cars, {});
  EXPECT_TRUE(g.contains(2.0, 10.0, 0.0, 20.0));
  EXPECT_FALSE(g.contains(0.5, 10.0, 0.0, 20.0));
  EXPECT_FALSE(g.contains(4.5, 10.0, 0.0, 20.0));
  EXPECT_FALSE(g.contains(2.0, 10.0, 0.0, 31.0));
  EXPECT_TRUE(g.interval(2.0, 14.0).empty());
}

TEST(GuidanceArea, ASlowEgoGetsTargetSpeedsDownToItsOwnSpeedLessTheMargin) {
  for (const auto& [v_ego, v_lo] : std::vector<std::pair<double, double>>{{25.0, 15.0}, {20.0, 15.0}, {18.0, 13.0}, {3.0, 0.0}}) {
    const std::vector<Car> cars{{"ego", 0, 0.0, v_ego, 5.0}};
    EXPECT_DOUBLE_EQ(area_of(cars, {}).params().v_min, v_lo) << "ego at " << v_ego << " m/s";
  }
  // What it is for: the ego stopped 5 m (bumper to bumper) behind a crashed car leaves for the next lane,
  // S1 = the ego on lane 1 with D(crash, ego) = 2 (lane-independent: the RSS distance is kept).
  const std::vector<Car> cars{{"ego", 0, 0.0, 0.0, 5.0}, {"crash", 0, 10.0, 0.0, 5.0}};
  const GuidanceArea leave = area_of(cars, {2}, 1);
  EXPECT_FALSE(leave.empty());
  // tau = 1, v = 2: rss(front 0, rear 2) = 0.2 + 0.025 + 2.5^2 / 10 = 0.85, so s <= 10 - 5 - 0.85.
  EXPECT_NEAR(leave.interval(1.0, 2.0).hi, 4.15, 1e-9);
  EXPECT_NEAR(leave.interval(1.0, 2.0).lo, 0.0, 1e-12);
  // With the paper's 15..30 m/s only, the RSS distance (25.55 m at 15 m/s) leaves nothing: stuck for good.
  GuidanceParams paper = wide_reach();
  paper.extend_to_slow_ego = false;
  EXPECT_TRUE(area_of(cars, {2}, 1, paper).empty());
}

TEST(GuidanceArea, AStoppedCarAheadOnTheTargetLaneIsKeptAtTheStandoff) {
  // A slow ego (3 m/s) and a stopped car 60 m ahead on its lane, class 2: the standoff comes on top of the
  // RSS distance (an end state must still be able to stop at the standoff), and the speeds reach down to 0.
  const std::vector<Car> cars{{"ego", 0, 0.0, 3.0, 5.0}, {"crash", 0, 60.0, 0.0, 5.0}};
  const GuidanceArea g = area_of(cars, {2});
  // v = 5: rss(front 0, rear 5) = 0.5 + 0.025 + 5.5^2 / 10 = 3.55: s <= 60 - 5 - 25 - 3.55.
  EXPECT_NEAR(g.interval(2.0, 5.0).hi, 60.0 - 5.0 - 25.0 - 3.55, 1e-9);
  // v = 20: rss(0, 20) = 2 + 0.025 + 20.5^2 / 10 = 44.05, plus 25.
  EXPECT_NEAR(g.interval(2.0, 20.0).hi, 60.0 - 5.0 - 25.0 - 44.05, 1e-9);
  // v = 0 (a stop): rss(0, 0) = 0.025 + 0.5^2 / 10 = 0.05.
  EXPECT_DOUBLE_EQ(g.params().v_min, 0.0);
  EXPECT_NEAR(g.interval(2.0, 0.0).hi, 60.0 - 5.0 - 25.0 - 0.05, 1e-9);
  // Off: the RSS distance only, and the slow ego's speeds from max(0, 3 - 5).
  GuidanceParams off = wide_reach();
  off.standoff.gap = 0.0;
  EXPECT_NEAR(area_of(cars, {2}, 0, off).interval(2.0, 5.0).hi, 60.0 - 5.0 - 3.55, 1e-9);
  // Not for a stopped car on another lane than the target lane (S1: the ego on lane 1).
  EXPECT_NEAR(area_of(cars, {2}, 1).interval(2.0, 5.0).hi, 60.0 - 5.0 - 3.55, 1e-9);
  // A car braking to a stop: at 2 m/s the standoff is 25 * (5 - 2) / (5 - 1) = 18.75 m; s(2) = 64 and
  // rss(front 2, rear 5) = 3.55 - 0.4 = 3.15. At 1 m/s or slower (a stopped IDM car jitters) all of it.
  const std::vector<Car> slow{{"ego", 0, 0.0, 3.0, 5.0}, {"slow", 0, 60.0, 2.0, 5.0}};
  EXPECT_NEAR(area_of(slow, {2}).interval(2.0, 5.0).hi, 64.0 - 5.0 - 18.75 - 3.15, 1e-9);
  const std::vector<Car> jitter{{"ego", 0, 0.0, 3.0, 5.0}, {"crash", 0, 60.0, 0.2, 5.0}};
  EXPECT_NEAR(area_of(jitter, {2}).interval(2.0, 5.0).hi, 60.4 - 5.0 - 25.0 - (3.55 - 0.2 * 0.2 / 10), 1e-9);
  // From 5 m/s none, and the speeds stay the paper's (v_min 15): s(2) = 170, the RSS distance rss(front 5,
  // rear 15) only.
  const std::vector<Car> moving{{"ego", 0, 0.0, 30.0, 5.0}, {"moving", 0, 160.0, 5.0, 5.0}};
  const GuidanceArea m = area_of(moving, {2});
  EXPECT_NEAR(m.interval(2.0, 15.0).hi, 170.0 - 5.0 - htsl::rss_distance(5.0, 15.0, htsl::RssParams{}), 1e-9);
  EXPECT_DOUBLE_EQ(m.params().v_min, GuidanceParams{}.v_min);  // no stop asked for: the paper's 15 m/s
  // At highway speed, speeds from 0 once the ego could not keep 15 m/s behind the crash until t_max = 4 s:
  // at 200 m ahead it could (200 - 5 - 25 - rss(0, 15) = 144.45 m >= 15 * 4), at 100 m not (44.45 m).
  const std::vector<Car> far{{"ego", 0, 0.0, 30.0, 5.0}, {"crash", 0, 200.0, 0.0, 5.0}};
  EXPECT_DOUBLE_EQ(area_of(far, {2}).params().v_min, 15.0);
  const std::vector<Car> near{{"ego", 0, 0.0, 30.0, 5.0}, {"crash", 0, 100.0, 0.0, 5.0}};
  EXPECT_DOUBLE_EQ(area_of(near, {2}).params().v_min, 0.0);
  const std::vector<Car> edge{{"ego", 0, 0.0, 30.0, 5.0}, {"crash", 0, 115.55 + 0.01, 0.0, 5.0}};
  EXPECT_DOUBLE_EQ(area_of(edge, {2}).params().v_min, 15.0);  // 60.01 m: just enough
  // An ego already inside the standoff has no area on that lane (it cannot reverse): it stops and holds.
  const std::vector<Car> close{{"ego", 0, 0.0, 0.0, 5.0}, {"crash", 0, 20.0, 0.0, 5.0}};
  EXPECT_TRUE(area_of(close, {2}).empty());
  EXPECT_FALSE(area_of(close, {2}, 0, off).empty());
}

TEST(GuidanceArea, BadInputIsRejectedWithANamedError) {
  const std::vector<Car> cars{kEgo, {"a", 0, 50.0, 20.0, 5.0}};
  const std::vector<std::string> unknown{"ego", "zz"};
  const LogicalState s1 = make_s1({0, 0}, {2});
  try {
    compute_area(cars, unknown, s1, 0.0, htsl::RssParams{});
    FAIL() << "expected an error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'zz'"), std::string::npos) << e.what();
  }
  const std::vector<std::string> no_ego{"a", "ego"};
  EXPECT_THROW(compute_area(cars, no_ego, s1, 0.0, htsl::RssParams{}), std::invalid_argument);
  const std::vector<std::string> three{"ego", "a", "a"};
  EXPECT_THROW(compute_area(cars, three, s1, 0.0, htsl::RssParams{}), std::invalid_argument);
  // Review 29: these were accepted (the test above threw only for the size mismatch).
  const auto message = [&](const std::vector<Car>& cs, const std::vector<std::string>& ids, const htsl::LogicalState& s) {
    try {
      (void)compute_area(cs, ids, s, 0.0, htsl::RssParams{});
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  {
    const std::vector<Car> two{{"ego", 1, 0.0, 25.0, 5.0}, {"a", 1, 40.0, 20.0, 5.0}};
    htsl::LogicalState ok;
    ok.lane = {1, 1};
    ok.dist = {0, -2, 2, 0};  // D(a, ego) = 2
    ASSERT_EQ(message(two, {"ego", "a"}, ok), "");
    EXPECT_EQ(message(two, {"ego", "ego"}, ok), "guidance: S1 names car 'ego' twice");
    std::vector<Car> twice = two;
    twice.push_back({"a", 2, 60.0, 20.0, 5.0});
    EXPECT_EQ(message(twice, {"ego", "a"}, ok), "guidance: two observed cars have the id 'a'");
    htsl::LogicalState skew = ok;
    skew.dist = {0, 2, 2, 0};
    EXPECT_EQ(message(two, {"ego", "a"}, skew), "guidance: S1 has D(a, ego) = 2 but D(ego, a) = 2");
    htsl::LogicalState off_road = ok;
    off_road.lane = {1, -1};
    EXPECT_EQ(message(two, {"ego", "a"}, off_road), "guidance: S1 puts car 'a' on lane -1");
    std::vector<Car> backwards = two;
    backwards[1].v = -1.0;
    EXPECT_NE(message(backwards, {"ego", "a"}, ok).find("car 'a': s must be finite, v finite and >= 0"), std::string::npos);
  }
  GuidanceParams bad;
  bad.t_max = 0.5;
  const auto ids = ids_of(cars);
  EXPECT_THROW(compute_area(cars, ids, s1, 0.0, htsl::RssParams{}, bad), std::invalid_argument);
  GuidanceParams negative_margin;
  negative_margin.low_speed_margin = -1.0;
  try {
    compute_area(cars, ids, s1, 0.0, htsl::RssParams{}, negative_margin);
    FAIL() << "expected an error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("low_speed_margin"), std::string::npos) << e.what();
  }
  for (const char* field : {"standoff.gap", "standoff.stopped_speed", "standoff.blend_speed"}) {
    GuidanceParams negative;
    const std::string f = field;
    (f == "standoff.gap"             ? negative.standoff.gap
     : f == "standoff.stopped_speed" ? negative.standoff.stopped_speed
                                     : negative.standoff.blend_speed) = -1.0;
    try {
      compute_area(cars, ids, s1, 0.0, htsl::RssParams{}, negative);
      ADD_FAILURE() << "expected an error for " << field;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  }
  std::vector<Car> nan_cars = cars;
  nan_cars[1].v = std::nan("");
  EXPECT_THROW(compute_area(nan_cars, ids, s1, 0.0, htsl::RssParams{}), std::invalid_argument);
  LogicalState bad_class = s1;
  bad_class.dist[2] = 3;
  EXPECT_THROW(compute_area(cars, ids, bad_class, 0.0, htsl::RssParams{}), std::invalid_argument);
}

TEST(GuidanceArea, NearbyLaneScopeDropsCarsFarFromTheCurrentAndTargetLanes) {
  // Ego on lane 0 keeping lane 0; a on lane 3 (three lanes away) at class 2 would cap s.
  const std::vector<Car> cars{kEgo, {"a", 3, 50.0, 20.0, 5.0}, {"b", 1, 60.0, 20.0, 5.0}};
  GuidanceParams nearby = wide_reach();
  nearby.lane_scope = LaneScope::kNearbyLanes;
  const GuidanceArea all = area_of(cars, {1, 2});
  const GuidanceArea near = area_of(cars, {1, 2}, 0, nearby);
  EXPECT_EQ(all.bounds().size(), 5u);   // reach x2, a x2 (class 1), b x1
  EXPECT_EQ(near.bounds().size(), 3u);  // reach x2, b x1 (lane 1 is adjacent)
  EXPECT_NEAR(near.interval(2.0, 25.0).hi, 100.0 - 5.0 - 27.55, 1e-9);
  // Cutting to lane 2 brings lane 3 within one lane of the target: a constrains again.
  const GuidanceArea cut = area_of(cars, {1, 2}, 2, nearby);
  EXPECT_EQ(cut.bounds().size(), 5u);
  // A car observed three lanes away but on lane 1 in S1 (a predicted cut_left) is nearby (review 29: it was dropped).
  const std::vector<Car> two{kEgo, {"a", 3, 50.0, 20.0, 5.0}};
  htsl::LogicalState s1;
  s1.lane = {0, 1};
  s1.dist.assign(4, 0);
  s1.set_d(1, 0, 2);
  const std::vector<std::string> ids{"ego", "a"};
  EXPECT_EQ(compute_area(two, ids, s1, 0.0, htsl::RssParams{}, nearby).bounds().size(), 3u);  // reach x2, a x1
  s1.lane = {0, 3};
  EXPECT_EQ(compute_area(two, ids, s1, 0.0, htsl::RssParams{}, nearby).bounds().size(), 2u);  // still far: dropped
}
