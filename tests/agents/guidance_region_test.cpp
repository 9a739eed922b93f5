#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "lgl/agents/guidance_region.hpp"
#include "lgl/agents/rss_check.hpp"
#include "lgl/guidance/area.hpp"

using namespace lgl;

namespace {

guidance::GuidanceArea make_area(int ego_lane, int target_lane, const std::vector<htsl::Car>& others,
                                 const std::vector<int>& d) {
  std::vector<htsl::Car> cars{{"ego", ego_lane, 100.0, 25.0, 5.0}};
  cars.insert(cars.end(), others.begin(), others.end());
  htsl::LogicalState s1;
  std::vector<std::string> ids;
  for (const auto& c : cars) {
    ids.push_back(c.id);
    s1.lane.push_back(c.lane);
  }
  s1.lane[0] = target_lane;
  s1.dist.assign(cars.size() * cars.size(), 0);
  for (std::size_t i = 1; i < cars.size(); ++i) s1.set_d(i, 0, d[i - 1]);
  return guidance::compute_area(cars, ids, s1, 0.0, htsl::RssParams{});
}

planning::PlanningContext context() {
  planning::PlanningContext ctx;
  ctx.ego.s = 100.0;
  ctx.ego.s_d = 25.0;
  ctx.ego.l = planning::RoadGeometry{}.lane_center_l(1);
  return ctx;
}

}  // namespace

TEST(GuidanceRegion, EverySampleLiesInTheGuidanceAreaOnTheTargetLaneCentre) {
  const planning::RoadGeometry road;
  const auto area = make_area(1, 2, {{"a", 2, 160.0, 22.0, 5.0}, {"b", 1, 80.0, 28.0, 5.0}}, {2, -2});
  ASSERT_FALSE(area.empty());
  const planning::SltvBoxRegion region = agents::guidance_region(area, road);
  const auto samples = region.candidates(context());
  ASSERT_FALSE(samples.empty());
  for (const auto& e : samples) {
    EXPECT_TRUE(e.has_s);
    EXPECT_NEAR(e.l, road.lane_center_l(2), 1e-12);  // planner l of lane 2's centre = (2 + 0.5) * 4
    // The area's l is the road y: lane 2's centre at y = 8.
    EXPECT_TRUE(area.contains(e.t, e.s, e.l - 0.5 * road.lane_width, e.v)) << e.t << " " << e.s << " " << e.v;
    EXPECT_TRUE(region.contains(e.t, e.s, e.l, e.v));
  }
  // Outside the area's s-interval or on another lane: not contained.
  const auto iv = area.interval(2.0, 20.0);
  EXPECT_FALSE(region.contains(2.0, iv.hi + 1.0, road.lane_center_l(2), 20.0));
  EXPECT_FALSE(region.contains(2.0, 0.5 * (iv.lo + iv.hi), road.lane_center_l(1), 20.0));
}

TEST(GuidanceRegion, TheSpeedGridReachesDownOnlyForASlowEgo) {
  const planning::RoadGeometry road;
  auto speeds = [&](double ego_v, agents::GuidanceRegionParams p) {
    const std::vector<htsl::Car> cars{{"ego", 1, 100.0, ego_v, 5.0}};
    htsl::LogicalState s1;
    s1.lane = {1};
    s1.dist = {0};
    const std::vector<std::string> ids{"ego"};
    const auto area = guidance::compute_area(cars, ids, s1, 0.0, htsl::RssParams{});
    planning::PlanningContext ctx = context();
    ctx.ego.s_d = ego_v;
    std::vector<double> v;
    for (const auto& e : agents::guidance_region(area, road, p).candidates(ctx)) v.push_back(e.v);
    return v;
  };
  auto has = [](const std::vector<double>& v, double x) {
    return std::any_of(v.begin(), v.end(), [x](double y) { return std::abs(y - x) < 1e-9; });
  };
  // 8 m/s: the area's range starts at 3 m/s; the grid (15 .. 30 m/s, 2.5 m/s apart) grows downwards with its
  // spacing (2.5 is below the area, so 5 m/s is the lowest sampled speed) and keeps its own nodes.
  const auto slow = speeds(8.0, {});
  ASSERT_FALSE(slow.empty());
  EXPECT_DOUBLE_EQ(*std::min_element(slow.begin(), slow.end()), 5.0);
  for (double v : {5.0, 7.5, 12.5, 15.0, 17.5, 20.0, 22.5, 30.0}) EXPECT_TRUE(has(slow, v)) << v;
  // A grid of one speed (20 m/s): left as it is at 25 m/s; for the slow ego the area's lowest speed is added.
  agents::GuidanceRegionParams one;
  one.v = {20.0, 20.0, 1};
  const auto one_fast = speeds(25.0, one);
  ASSERT_FALSE(one_fast.empty());
  for (double v : one_fast) EXPECT_DOUBLE_EQ(v, 20.0);
  const auto one_slow = speeds(8.0, one);
  EXPECT_TRUE(has(one_slow, 3.0));
  EXPECT_TRUE(has(one_slow, 20.0));
  const auto fast = speeds(25.0, {});
  ASSERT_FALSE(fast.empty());
  EXPECT_DOUBLE_EQ(*std::min_element(fast.begin(), fast.end()), 15.0);
}

TEST(GuidanceRegion, AnEmptyAreaProposesNothing) {
  const planning::RoadGeometry road;
  // Squeezed between a slow car ahead at class 2 and a fast one behind at -2 (see area_test).
  const auto area = make_area(0, 0, {{"a", 0, 130.0, 20.0, 5.0}, {"b", 1, 90.0, 30.0, 5.0}}, {2, -2});
  ASSERT_TRUE(area.empty());
  const planning::SltvBoxRegion region = agents::guidance_region(area, road);
  EXPECT_TRUE(region.candidates(context()).empty());
}

namespace {
planning::Trajectory straight(double x0, double y, double v, double a, double duration) {
  planning::Trajectory tr;
  for (double t = 0.0; t <= duration + 1e-9; t += 0.1) {
    planning::TrajectoryPoint p;
    p.t = t;
    p.x = x0 + v * t + 0.5 * a * t * t;
    p.y = y;
    p.speed = v + a * t;
    tr.points.push_back(p);
  }
  return tr;
}
}  // namespace

TEST(RssCheck, ClosingOnASlowLeaderIsRejectedKeepingDistanceIsNot) {
  const sim::Road road;
  const htsl::RssParams rss;
  // Leader 50 m ahead (centre) at 20 m/s on lane 0. Ego at 25 m/s: rss(20, 25) = 27.55 m; bumper
  // gap at t = 0 is 45 m, shrinking by 5 m/s -> below 27.55 after ~3.5 s.
  const std::vector<planning::Obstacle> leader{{50.0, 0.0, 0.0, 20.0, 5.0, 2.0}};
  EXPECT_FALSE(agents::keeps_rss_front(straight(0.0, 0.0, 25.0, 0.0, 4.0), leader, road, rss, 5.0, 2.0));
  EXPECT_TRUE(agents::keeps_rss_front(straight(0.0, 0.0, 25.0, 0.0, 3.0), leader, road, rss, 5.0, 2.0));
  // Braking to the leader's speed keeps it.
  EXPECT_TRUE(agents::keeps_rss_front(straight(0.0, 0.0, 25.0, -1.25, 4.0), leader, road, rss, 5.0, 2.0));
  // Two lanes away the leader is irrelevant.
  EXPECT_TRUE(agents::keeps_rss_front(straight(0.0, 8.0, 25.0, 0.0, 4.0), leader, road, rss, 5.0, 2.0));
  // Halfway into lane 0 (y = 2.5: the body overlaps lane 0) it counts.
  EXPECT_FALSE(agents::keeps_rss_front(straight(0.0, 2.5, 25.0, 0.0, 4.0), leader, road, rss, 5.0, 2.0));
}

TEST(RssCheck, AnExistingCutInIsToleratedWhileTheMarginDoesNotShrink) {
  const sim::Road road;
  const htsl::RssParams rss;
  // A car cut in 12 m ahead at the ego's speed: rss(25, 25) = 5.05 m > gap 7 m? No: gap 7 > 5.05.
  // Make it slower: 24 m/s -> rss(24, 25) = 9.95 m > 7 m: broken at t = 0.
  const std::vector<planning::Obstacle> cut_in{{12.0, 0.0, 0.0, 24.0, 5.0, 2.0}};
  EXPECT_FALSE(agents::keeps_rss_front(straight(0.0, 0.0, 25.0, 0.0, 2.0), cut_in, road, rss, 5.0, 2.0));
  EXPECT_TRUE(agents::keeps_rss_front(straight(0.0, 0.0, 25.0, -3.0, 2.0), cut_in, road, rss, 5.0, 2.0));
}
