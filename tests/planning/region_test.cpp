#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "lgl/planning/sampling_region.hpp"

using namespace lgl::planning;

namespace {
PlanningContext ctx_at(double s, double v) {
  PlanningContext c;
  c.ego = FrenetState{s, v, 0, 6.0, 0, 0};
  return c;
}
}  // namespace

TEST(DefaultRegion, ProposesEveryLaneCentreTimeAndSpeed) {
  const DefaultRegion region;
  const auto c = region.candidates(ctx_at(0, 25));
  const auto& p = region.params();
  EXPECT_EQ(static_cast<int>(c.size()), p.road.lanes_count * p.t.count * p.v.count);
  for (const auto& e : c) {
    EXPECT_FALSE(e.has_s);
    EXPECT_TRUE(region.contains(e.t, std::numeric_limits<double>::quiet_NaN(), e.l, e.v));
    EXPECT_NEAR(std::fmod(e.l - 2.0, 4.0), 0.0, 1e-12);  // lane centres 2, 6, 10, 14
  }
  EXPECT_FALSE(region.contains(2.0, 0.0, 4.0, 20.0));   // lane boundary, not a centre
  EXPECT_FALSE(region.contains(5.0, 0.0, 6.0, 20.0));   // T beyond grid
  EXPECT_FALSE(region.contains(2.0, 0.0, 6.0, 45.0));   // speed beyond grid
  EXPECT_TRUE(region.contains(2.5, 1e9, 6.0, 22.0));    // inside the hulls, s free
}

TEST(SltvBoxRegion, CandidatesInsideIntervalAndReach) {
  SltvBoxParams p;
  p.l_band = {4.0, 8.0};
  // Allowed s behind a leader at 80 m moving at 20 m/s, minus a speed-dependent gap.
  p.s_interval = [](double t, double v) { return Interval{-1e9, 80.0 + 20.0 * t - 0.5 * v}; };
  const SltvBoxRegion region(p);
  const PlanningContext ctx = ctx_at(10.0, 25.0);
  const auto c = region.candidates(ctx);
  ASSERT_FALSE(c.empty());
  for (const auto& e : c) {
    EXPECT_TRUE(e.has_s);
    EXPECT_DOUBLE_EQ(e.l, 6.0);
    EXPECT_TRUE(region.contains(e.t, e.s, e.l, e.v));
    const Interval reach = reachable_s(ctx.ego, e.t, ctx.max_accel, ctx.max_decel);
    EXPECT_GE(e.s, reach.lo - 1e-9);
    EXPECT_LE(e.s, reach.hi + 1e-9);
  }
  EXPECT_FALSE(region.contains(2.0, 200.0, 6.0, 20.0));  // beyond the leader
  EXPECT_FALSE(region.contains(2.0, 50.0, 9.0, 20.0));   // outside the band
}

TEST(SltvBoxRegion, VelocityKeepingSampleIsTheQuarticsEndAndOnlyInsideTheInterval) {
  SltvBoxParams p;
  p.l_band = {4.0, 8.0};
  p.t = {4.0, 4.0, 1};
  p.v = {30.0, 30.0, 1};
  p.velocity_keeping_sample = true;
  const PlanningContext ctx = ctx_at(10.0, 20.0);  // ds/dt 20 m/s, d2s/dt2 0
  // By hand: s(t) = 10 + 20 t + c3 t^3 + c4 t^4 with s'(4) = 30, s''(4) = 0: c4 = -5/64, c3 = 10/16, so
  // s(4) = 10 + 80 + 40 - 20 = 110 m (velocity keeping from 20 to 30 m/s in 4 s covers 100 m).
  auto cells = SltvBoxRegion(p).candidates(ctx);
  ASSERT_EQ(static_cast<int>(cells.size()), p.s_count + 1);
  EXPECT_NEAR(cells.front().s, 110.0, 1e-9);
  EXPECT_TRUE(cells.front().has_s);
  // Accelerating at 2 m/s^2 at plan time: s = 10 + 20 t + t^2 + c3 t^3 + c4 t^4 with s'(4) = 30, s''(4) = 0:
  // 6 c3 T + 12 c4 T^2 = -2 and 3 c3 T^2 + 4 c4 T^3 = 30 - 20 - 8, so c4 = -3/64, c3 = 7/24 and
  // s(4) = 10 + 80 + 16 + 56/3 - 12 = 112.667 m (ignoring s_dd would give 110).
  PlanningContext accelerating = ctx;
  accelerating.ego.s_dd = 2.0;
  EXPECT_NEAR(SltvBoxRegion(p).candidates(accelerating).front().s, 10.0 + 80.0 + 16.0 + 56.0 / 3.0 - 12.0, 1e-9);
  // Not inside the interval (the ego must stay 5 m short of it): not proposed.
  p.s_interval = [](double, double) { return Interval{-1e9, 105.0}; };
  cells = SltvBoxRegion(p).candidates(ctx);
  EXPECT_EQ(static_cast<int>(cells.size()), p.s_count);
  for (const auto& e : cells) EXPECT_LE(e.s, 105.0);
  // Off: the grid only.
  p.s_interval = {};
  p.velocity_keeping_sample = false;
  EXPECT_EQ(static_cast<int>(SltvBoxRegion(p).candidates(ctx).size()), p.s_count);
}

TEST(SltvBoxRegion, EmptyIntervalsGiveNoCandidates) {
  SltvBoxParams p;
  p.s_interval = [](double, double) { return Interval{10.0, 5.0}; };
  EXPECT_TRUE(SltvBoxRegion(p).candidates(ctx_at(0, 20)).empty());
  // An interval entirely behind the ego is dropped, not collapsed onto a point outside it.
  p.s_interval = [](double, double) { return Interval{-50.0, -10.0}; };
  EXPECT_TRUE(SltvBoxRegion(p).candidates(ctx_at(0, 20)).empty());
}

TEST(SltvBoxRegion, MinLengthDropsShortCells) {
  SltvBoxParams p;
  p.min_s_length = 2.0;
  p.s_interval = [](double t, double) { return Interval{20.0 * t, 20.0 * t + (t < 2.5 ? 1.0 : 5.0)}; };
  const auto c = SltvBoxRegion(p).candidates(ctx_at(0, 20));
  ASSERT_FALSE(c.empty());
  for (const auto& e : c) EXPECT_GT(e.t, 2.5);
}

TEST(ReachableS, HandComputed) {
  const FrenetState ego{100.0, 20.0, 0, 0, 0, 0};
  const Interval r = reachable_s(ego, 2.0, 5.0, 10.0);
  EXPECT_DOUBLE_EQ(r.hi, 100 + 40 + 10);
  EXPECT_DOUBLE_EQ(r.lo, 100 + 20.0 * 20.0 / 20.0);  // stops after 2 s: 20 m
  const Interval r2 = reachable_s(ego, 1.0, 5.0, 10.0);
  EXPECT_DOUBLE_EQ(r2.lo, 100 + 20 - 5);
  // Speed-capped: 20 -> 25 m/s in 1 s (22.5 m), then 25 m/s for 1 s.
  const Interval r3 = reachable_s(ego, 2.0, 5.0, 10.0, 25.0);
  EXPECT_DOUBLE_EQ(r3.hi, 100 + 22.5 + 25);
  EXPECT_DOUBLE_EQ(r3.lo, r.lo);
  // Cap not reached within t: unchanged.
  EXPECT_DOUBLE_EQ(reachable_s(ego, 2.0, 5.0, 10.0, 31.0).hi, r.hi);
  // Already above the cap: at most its current speed.
  EXPECT_DOUBLE_EQ(reachable_s(ego, 2.0, 5.0, 10.0, 15.0).hi, 100 + 40);
}

TEST(Regions, RejectBadParameters) {
  DefaultRegionParams d;
  d.t = {0.0, 4.0, 4};
  EXPECT_THROW(DefaultRegion{d}, std::invalid_argument);
  SltvBoxParams s;
  s.s_count = 0;
  EXPECT_THROW(SltvBoxRegion{s}, std::invalid_argument);
}
