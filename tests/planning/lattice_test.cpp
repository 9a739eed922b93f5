#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <span>
#include <stdexcept>
#include <vector>

#include "lgl/planning/geometry.hpp"
#include "lgl/planning/lattice.hpp"

using namespace lgl::planning;

namespace {

const RoadGeometry kRoad{4, 4.0};
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

CartesianState ego_at(double x, int lane, double v) {
  return CartesianState{x, 4.0 * lane, 0.0, v, 0.0, 0.0};
}

// Random traffic that does not overlap the ego now (HighwayEnv frame: lane k at y = 4k).
std::vector<Obstacle> random_traffic(std::mt19937_64& rng, int n) {
  std::uniform_int_distribution<int> lane(0, 3);
  std::uniform_real_distribution<double> x(-60.0, 160.0), v(15.0, 30.0);
  std::vector<Obstacle> obs;
  while (static_cast<int>(obs.size()) < n) {
    Obstacle o{x(rng), 4.0 * lane(rng), 0.0, v(rng), 5.0, 2.0};
    bool clash = std::abs(o.y - 4.0) < 0.1 && std::abs(o.x) < 15.0;
    for (const auto& q : obs) clash = clash || (std::abs(q.y - o.y) < 0.1 && std::abs(q.x - o.x) < 8.0);
    if (!clash) obs.push_back(o);
  }
  return obs;
}

// Independent collision oracle: actual (un-inflated) boxes, trajectory linearly interpolated at
// 4x the planner's time resolution, obstacles at constant speed.
bool oracle_collides(const Trajectory& tr, const std::vector<Obstacle>& obs) {
  const auto& p = tr.points;
  for (std::size_t i = 0; i + 1 < p.size(); ++i) {
    for (int k = 0; k < 4; ++k) {
      const double u = k / 4.0;
      const double t = p[i].t + u * (p[i + 1].t - p[i].t);
      const OrientedBox ego{p[i].x + u * (p[i + 1].x - p[i].x), p[i].y + u * (p[i + 1].y - p[i].y),
                            p[i].heading + u * (p[i + 1].heading - p[i].heading), 5.0, 2.0};
      for (const auto& o : obs) {
        const OrientedBox b{o.x + o.speed * t, o.y, 0.0, o.length, o.width};
        if (boxes_overlap(ego, b)) return true;
      }
    }
  }
  return false;
}

SltvBoxRegion guidance_like_region(int lane, double leader_s, double leader_v) {
  SltvBoxParams p;
  p.l_band = {kRoad.lane_width * lane, kRoad.lane_width * (lane + 1)};
  p.min_s_length = 2.0;
  // Stay behind a leader (centre s(t) = leader_s + leader_v t) by length + an RSS-like gap.
  p.s_interval = [=](double t, double v) {
    const double gap = 5.0 + 0.1 * v + std::max(0.0, (v * v - leader_v * leader_v) / 10.0);
    return Interval{-std::numeric_limits<double>::infinity(), leader_s + leader_v * t - gap};
  };
  return SltvBoxRegion(p);
}

}  // namespace

TEST(Lattice, EndStatesInsideRegionAndNoCollisionsOverRandomScenes) {
  std::mt19937_64 rng(42);
  LatticePlanner planner({}, kRoad);
  const DefaultRegion def(DefaultRegionParams{kRoad});
  Trajectory out;
  int ok_default = 0, ok_guided = 0;
  for (int scene = 0; scene < 60; ++scene) {
    const auto obs = random_traffic(rng, 10);
    const CartesianState ego = ego_at(0.0, 1, 25.0);
    // The planner's frame: l = y + 2, s = x.
    const auto guided = guidance_like_region(std::uniform_int_distribution<int>(0, 3)(rng), 60.0, 20.0);
    for (const SamplingRegion* region : {static_cast<const SamplingRegion*>(&def),
                                         static_cast<const SamplingRegion*>(&guided)}) {
      const PlanResult r = planner.plan({ego, region, obs, nullptr, 0.0}, out);
      if (!r.ok()) {
        EXPECT_TRUE(out.points.empty());
        continue;
      }
      (region == &def ? ok_default : ok_guided)++;
      const EndState& e = out.end;
      EXPECT_TRUE(region->contains(e.t, e.has_s ? e.s : kNaN, e.l, e.v)) << "scene " << scene;
      // The trajectory really reaches the end state it claims.
      const std::size_t kT = static_cast<std::size_t>(std::lround(e.t / planner.params().dt));
      ASSERT_LT(kT, out.points.size());
      EXPECT_NEAR(out.points[kT].l, e.l, 1e-6);
      EXPECT_NEAR(out.points[kT].speed, std::abs(e.v), 1e-6);
      if (e.has_s) {
        EXPECT_NEAR(out.points[kT].s, e.s, 1e-6);
      }
      EXPECT_FALSE(planner.trajectory_collides(out, obs)) << "scene " << scene;
      EXPECT_FALSE(oracle_collides(out, obs)) << "scene " << scene;
    }
  }
  // The scenes are not all impossible: most plans succeed.
  EXPECT_GT(ok_default, 40);
  EXPECT_GT(ok_guided, 20);
}

TEST(Lattice, LimitsRespectedOnReturnedTrajectories) {
  std::mt19937_64 rng(7);
  LatticeParams params;
  LatticePlanner planner(params, kRoad);
  const DefaultRegion def(DefaultRegionParams{kRoad});
  Trajectory out;
  int ok = 0;
  for (int scene = 0; scene < 40; ++scene) {
    const auto obs = random_traffic(rng, 10);
    const double v0 = std::uniform_real_distribution<double>(10.0, 35.0)(rng);
    if (!planner.plan({ego_at(0.0, 1, v0), &def, obs, nullptr, 0.0}, out).ok()) continue;
    ++ok;
    for (std::size_t i = 0; i < out.points.size(); ++i) {
      const TrajectoryPoint& q = out.points[i];
      EXPECT_LE(q.speed, params.speed_max + 1e-9);
      EXPECT_LE(q.speed, std::max(params.speed_cap + params.speed_cap_tolerance, v0 - params.speed_cap_decel * q.t) + 1e-9);
      EXPECT_LE(q.acceleration, params.accel_max + 1e-9);
      EXPECT_GE(q.acceleration, -params.decel_max - 1e-9);
      if (q.speed > params.curvature_min_speed) {
        EXPECT_LE(std::abs(q.curvature), params.curvature_max);
      }
      EXPECT_LE(q.speed * q.speed * std::abs(q.curvature), params.lateral_accel_max + 1e-9);
      EXPECT_GE(q.l, 0.0);
      EXPECT_LE(q.l, kRoad.width());
      if (i > 0) {
        EXPECT_GE(q.s, out.points[i - 1].s - 1e-9) << "ds/dt < 0: the ego reversed";
      }
    }
  }
  EXPECT_GT(ok, 30) << "most scenes have a feasible, collision-free plan";
}

// A car standing still under a braking command (the last cycle braked to 0 within its period) cannot
// decelerate further: the plan starts from its stop instead of rejecting every candidate for ds/dt < 0.
TEST(Lattice, PlansFromAStandstillUnderABrakingCommand) {
  LatticePlanner planner({}, kRoad);
  const DefaultRegion def(DefaultRegionParams{kRoad});
  Trajectory out;
  for (const double a0 : {0.0, -1.5, -9.0}) {
    CartesianState ego = ego_at(0.0, 1, 0.0);
    ego.acceleration = a0;
    const PlanResult r = planner.plan({ego, &def, {}, nullptr, 0.0}, out);
    ASSERT_TRUE(r.ok()) << "a0 = " << a0 << ": " << r.reason();
    EXPECT_GE(out.points.front().acceleration, 0.0) << "a0 = " << a0;
    for (const TrajectoryPoint& q : out.points) EXPECT_GE(q.speed, 0.0);
  }
}

// No returned plan turns faster than a path of curvature <= curvature_max could: its heading differs from
// the start's by at most curvature_max times the path driven (chords for the arc, 5 % and 1 mrad of slack).
// Independent of how the planner builds the path; from rest and slow, where the curvature of the motion in
// time says nothing (review 24: a plan 8 m behind a stopped car turned to 54 degrees within 0.3 s).
TEST(Lattice, NoPlanFromRestOrSlowTurnsFasterThanTheCurvatureLimit) {
  const LatticeParams params;
  LatticePlanner planner(params, kRoad);
  const DefaultRegion def(DefaultRegionParams{kRoad});
  std::mt19937_64 rng(11);
  Trajectory out;
  int lane_changes = 0;
  for (int scene = 0; scene < 30; ++scene) {
    const double v0 = std::uniform_real_distribution<double>(0.0, 2.0)(rng);
    // a stopped car ahead on the ego's lane, so that lane changes are among the cheapest plans
    const std::vector<Obstacle> stopped{{std::uniform_real_distribution<double>(12.0, 40.0)(rng), 4.0, 0.0, 0.0, 5.0, 2.0}};
    if (!planner.plan({ego_at(0.0, 1, v0), &def, stopped, nullptr, 0.0}, out).ok()) continue;
    lane_changes += std::abs(out.points.back().l - out.points.front().l) > 2.0;
    double driven = 0.0;
    for (std::size_t i = 1; i < out.points.size(); ++i) {
      const TrajectoryPoint& q = out.points[i];
      driven += std::hypot(q.x - out.points[i - 1].x, q.y - out.points[i - 1].y);
      if (q.speed > 1e-6) {
        EXPECT_LE(std::abs(q.heading), params.curvature_max * driven * 1.05 + 1e-3) << "scene " << scene << " t " << q.t;
      }
    }
  }
  EXPECT_GT(lane_changes, 5) << "the scenes exercise lane changes from rest or slow";
}

// A region whose manoeuvre is shorter than the sampling step has no sample inside it, so no limit could be
// checked (review 24: a 4 m lane change in T = 0.05 s, peak lateral acceleration 9238 m/s^2, came back ok).
TEST(Lattice, DurationsShorterThanTheSamplingStepAreInfeasible) {
  LatticePlanner planner({}, kRoad);
  const auto box = [](double T, double l_lo, double l_hi) {
    SltvBoxParams p;
    p.l_band = {l_lo, l_hi};
    p.t = {T, T, 1};
    p.v = {25.0, 25.0, 1};
    p.s_count = 1;
    p.s_interval = [](double, double) { return Interval{-1e9, 1e9}; };
    return SltvBoxRegion(p);
  };
  Trajectory out;
  for (const double T : {0.05, 0.099, 1e-70}) {
    const SltvBoxRegion jump = box(T, 8.0, 12.0);
    EXPECT_EQ(planner.plan({ego_at(0.0, 1, 25.0), &jump, {}, nullptr, 0.0}, out).status, PlanStatus::kAllInfeasible) << T;
  }
  const SltvBoxRegion keep = box(0.1, 4.0, 8.0);  // T = dt, staying on the lane at its speed: fine
  EXPECT_TRUE(planner.plan({ego_at(0.0, 1, 25.0), &keep, {}, nullptr, 0.0}, out).ok());
}

// Point 0 is the state the ego is in; a start just outside a limit (pure pursuit may command up to
// 10 m/s^2, the planner allows 6) must leave the plans that return inside the limits (review 24: every
// one of the 144 candidates was rejected at t = 0).
TEST(Lattice, AStartStateOutsideTheLimitsDoesNotRejectEveryCandidate) {
  const LatticeParams params;
  LatticePlanner planner(params, kRoad);
  const DefaultRegion def(DefaultRegionParams{kRoad});
  Trajectory out;
  CartesianState accelerating = ego_at(0.0, 1, 20.0);
  accelerating.acceleration = 6.1;
  EXPECT_TRUE(planner.plan({accelerating, &def, {}, nullptr, 0.0}, out).ok());
  for (std::size_t i = 1; i < out.points.size(); ++i) EXPECT_LE(out.points[i].acceleration, params.accel_max + 1e-9);
  CartesianState steering = ego_at(0.0, 1, 30.0);
  steering.curvature = 0.01;  // v^2 kappa = 9 m/s^2 > lateral_accel_max
  EXPECT_TRUE(planner.plan({steering, &def, {}, nullptr, 0.0}, out).ok());
  for (std::size_t i = 1; i < out.points.size(); ++i)
    EXPECT_LE(out.points[i].speed * out.points[i].speed * std::abs(out.points[i].curvature), params.lateral_accel_max + 1e-9);
}

// The speed cap (docs/planning.md): no point of a returned trajectory is faster than
// max(cap + tolerance, v0 - cap_decel * t), so from above the cap it slows down. Checked over random scenes, ego speeds below and above the
// cap, in the default region (end speeds up to 40 m/s) and in a region whose s-interval reaches far
// ahead (the far s-targets whose quintics overshot). Without the cap the same scenes do exceed it.
TEST(Lattice, SpeedCapBoundsEveryReturnedTrajectory) {
  const DefaultRegion def(DefaultRegionParams{kRoad});
  SltvBoxParams far;
  far.l_band = {4.0, 8.0};
  far.s_interval = [](double t, double) { return Interval{0.0, 40.0 * t}; };  // the area's 40 m/s reach
  const SltvBoxRegion far_region(far);
  const auto run = [&](double cap, int& ok, int& above) {
    std::mt19937_64 rng(11);
    LatticeParams params;
    params.speed_cap = cap;
    LatticePlanner planner(params, kRoad);
    Trajectory out;
    ok = above = 0;
    for (int scene = 0; scene < 40; ++scene) {
      const auto obs = random_traffic(rng, 6);
      const double v0 = std::uniform_real_distribution<double>(20.0, 36.0)(rng);
      for (const SamplingRegion* region : {static_cast<const SamplingRegion*>(&def),
                                           static_cast<const SamplingRegion*>(&far_region)}) {
        if (!planner.plan({ego_at(0.0, 1, v0), region, obs, nullptr, 0.0}, out).ok()) continue;
        ++ok;
        bool exceeds = false;
        for (const auto& q : out.points) {
          const double bound = std::max(30.0 + 0.5, v0 - 1.0 * q.t);  // defaults, by hand
          exceeds = exceeds || q.speed > bound + 1e-9;
          if (std::isfinite(cap)) {
            EXPECT_LE(q.speed, bound + 1e-9) << "scene " << scene << " v0 " << v0 << " t " << q.t;
          }
        }
        above += exceeds ? 1 : 0;
      }
    }
  };
  int ok = 0, above = 0;
  run(30.0, ok, above);
  EXPECT_GT(ok, 40);  // the cap leaves most scenes plannable
  EXPECT_EQ(above, 0);
  int ok_free = 0, above_free = 0;
  run(std::numeric_limits<double>::infinity(), ok_free, above_free);
  EXPECT_GT(above_free, 10);  // the check can fail: uncapped plans exceed the bound
}

TEST(Lattice, BlockedLaneMakesThePlannerChangeLane) {
  LatticePlanner planner({}, kRoad);
  const DefaultRegion def(DefaultRegionParams{kRoad});
  Trajectory out;
  // Free road: the planner keeps its lane (a lane change costs lateral offset).
  PlanResult r = planner.plan({ego_at(0.0, 1, 30.0), &def, {}, nullptr, 0.0}, out);
  ASSERT_TRUE(r.ok());
  EXPECT_DOUBLE_EQ(out.end.l, kRoad.lane_center_l(1));
  // A stopped car 50 m ahead in the ego lane: stopping from 30 m/s in 50 m needs more than the
  // braking limit with a quartic profile, so the planner must leave lane 1.
  const std::vector<Obstacle> obs{{50.0, 4.0, 0.0, 0.0, 5.0, 2.0}};
  r = planner.plan({ego_at(0.0, 1, 30.0), &def, obs, nullptr, 0.0}, out);
  ASSERT_TRUE(r.ok()) << r.reason();
  EXPECT_NE(out.end.l, kRoad.lane_center_l(1));
  EXPECT_GT(r.stats.colliding, 0);
  EXPECT_FALSE(oracle_collides(out, obs));
  // Block lane 2 too (a car alongside there at the same speed): the only way out is lane 0.
  const std::vector<Obstacle> obs2{{50.0, 4.0, 0.0, 0.0, 5.0, 2.0}, {0.0, 8.0, 0.0, 30.0, 5.0, 2.0}};
  r = planner.plan({ego_at(0.0, 1, 30.0), &def, obs2, nullptr, 0.0}, out);
  ASSERT_TRUE(r.ok()) << r.reason();
  EXPECT_DOUBLE_EQ(out.end.l, kRoad.lane_center_l(0));
  EXPECT_FALSE(oracle_collides(out, obs2));
  // And with lane 0 blocked as well, every candidate collides or is infeasible.
  const std::vector<Obstacle> obs3{{50.0, 4.0, 0.0, 0.0, 5.0, 2.0}, {0.0, 8.0, 0.0, 30.0, 5.0, 2.0},
                                   {0.0, 0.0, 0.0, 30.0, 5.0, 2.0}};
  r = planner.plan({ego_at(0.0, 1, 30.0), &def, obs3, nullptr, 0.0}, out);
  EXPECT_EQ(r.status, PlanStatus::kAllColliding);
}

TEST(Lattice, EmptyRegionFailsWithReason) {
  LatticePlanner planner({}, kRoad);
  SltvBoxParams p;
  p.s_interval = [](double, double) { return Interval{1.0, 0.0}; };
  const SltvBoxRegion empty(p);
  Trajectory out;
  out.points.resize(3);
  const PlanResult r = planner.plan({ego_at(0.0, 1, 25.0), &empty, {}, nullptr, 0.0}, out);
  EXPECT_EQ(r.status, PlanStatus::kNoCandidate);
  EXPECT_STREQ(r.reason(), "no candidate in region");
  EXPECT_EQ(r.stats.candidates, 0);
  EXPECT_TRUE(out.points.empty());
}

TEST(Lattice, AllInfeasibleAndAllCollidingAreDistinguished) {
  LatticePlanner planner({}, kRoad);
  Trajectory out;
  // Stop from 40 m/s within 1 s: 40 m/s^2 > decel_max.
  DefaultRegionParams dp{kRoad};
  dp.t = {1.0, 1.0, 1};
  dp.v = {0.0, 0.0, 1};
  const DefaultRegion stop(dp);
  PlanResult r = planner.plan({ego_at(0.0, 1, 40.0), &stop, {}, nullptr, 0.0}, out);
  EXPECT_EQ(r.status, PlanStatus::kAllInfeasible);
  EXPECT_EQ(r.stats.infeasible, r.stats.candidates);
  // A car overlapping the ego now: every candidate collides at t = 0.
  const DefaultRegion def(DefaultRegionParams{kRoad});
  const std::vector<Obstacle> obs{{1.0, 4.0, 0.0, 25.0, 5.0, 2.0}};
  r = planner.plan({ego_at(0.0, 1, 25.0), &def, obs, nullptr, 0.0}, out);
  EXPECT_EQ(r.status, PlanStatus::kAllColliding);
  EXPECT_EQ(r.stats.colliding, r.stats.candidates - r.stats.infeasible);
  EXPECT_GT(r.stats.colliding, 0);
}

// A validator that accepts from its (k+1)-th call on and records the end point of every candidate it sees.
class RejectFirst final : public TrajectoryValidator {
 public:
  explicit RejectFirst(int k) : k_(k) {}
  bool valid(std::span<const TrajectoryPoint> points) const override {
    first_points.push_back(points.front());
    ends.push_back(points.back());
    return static_cast<int>(ends.size()) > k_;
  }
  mutable std::vector<TrajectoryPoint> first_points, ends;

 private:
  int k_;
};

// The planner returns the cheapest collision-free candidate the request's validator accepts: the validator sees
// the collision-free candidates cheapest first, each starting at the plan's start state; rejecting the first k
// gives the (k+1)-th; rejecting all gives kAllRejected and no trajectory; it never sees a colliding one; and
// with max_validated = k it judges only the k cheapest.
TEST(Lattice, AValidatorGetsTheCollisionFreeCandidatesCheapestFirst) {
  LatticePlanner planner({}, kRoad);
  const DefaultRegion def(DefaultRegionParams{kRoad});
  const std::vector<Obstacle> obs{{60.0, 4.0, 0.0, 10.0, 5.0, 2.0}};  // a slower car ahead on the ego's lane
  const CartesianState ego = ego_at(0.0, 1, 28.0);
  Trajectory plain, out;
  const PlanResult r0 = planner.plan({ego, &def, obs, nullptr, 0.0}, plain);
  ASSERT_TRUE(r0.ok());
  const RejectFirst all(1 << 30);
  PlanRequest request{ego, &def, obs, nullptr, 0.0};
  request.validator = &all;
  const PlanResult none = planner.plan(request, out);
  EXPECT_EQ(none.status, PlanStatus::kAllRejected);
  EXPECT_STREQ(none.reason(), "the validator rejected every collision-free candidate it judged (all, or its budget max_validated)");
  EXPECT_TRUE(out.points.empty());
  EXPECT_GT(none.stats.colliding, 0);
  EXPECT_EQ(none.stats.rejected, none.stats.candidates - none.stats.infeasible - none.stats.colliding);
  ASSERT_EQ(static_cast<int>(all.ends.size()), none.stats.rejected);
  // The first one it saw is the plain plan's; every one starts at the ego's state and none collides.
  EXPECT_EQ(all.ends.front().x, plain.points.back().x);
  EXPECT_EQ(all.ends.front().y, plain.points.back().y);
  for (const TrajectoryPoint& p : all.first_points) {
    EXPECT_EQ(p.t, 0.0);
    EXPECT_NEAR(p.x, 0.0, 1e-9);
    EXPECT_NEAR(p.y, 4.0, 1e-9);
  }
  for (int k : {1, 3, 10}) {
    const RejectFirst some(k);
    request.validator = &some;
    const PlanResult r = planner.plan(request, out);
    ASSERT_TRUE(r.ok()) << k;
    EXPECT_EQ(r.stats.rejected, k);
    EXPECT_EQ(out.points.back().x, all.ends[static_cast<std::size_t>(k)].x) << k;
    EXPECT_EQ(out.points.back().y, all.ends[static_cast<std::size_t>(k)].y) << k;
    EXPECT_GE(out.cost, plain.cost);
    EXPECT_FALSE(oracle_collides(out, obs));
    // With a budget of k judgements the same validator makes the plan fail: the (k+1)-th is never judged.
    const RejectFirst budgeted(k);
    request.validator = &budgeted;
    request.max_validated = k;
    const PlanResult failed = planner.plan(request, out);
    EXPECT_EQ(failed.status, PlanStatus::kAllRejected) << k;
    EXPECT_EQ(failed.stats.rejected, k);
    EXPECT_EQ(static_cast<int>(budgeted.ends.size()), k);
    EXPECT_TRUE(out.points.empty());
    request.max_validated = std::numeric_limits<int>::max();
  }
  request.max_validated = 0;  // would judge one candidate all the same (review 31)
  EXPECT_THROW(planner.plan(request, out), std::invalid_argument);
}

TEST(Lattice, TrajectoryCollidesPredictsObstaclesAlongTheTrajectory) {
  LatticePlanner planner({}, kRoad);
  const SltvBoxRegion lane1 = guidance_like_region(1, 1000.0, 30.0);
  Trajectory kept;
  ASSERT_TRUE(planner.plan({ego_at(0.0, 1, 25.0), &lane1, {}, nullptr, 0.0}, kept).ok());
  const TrajectoryPoint& last = kept.points.back();
  ASSERT_GT(last.t, 1.0);
  // A car at 15 m/s that reaches the trajectory's end point at its end time (constant speed).
  const Obstacle meeting{last.x - 15.0 * last.t, last.y, 0.0, 15.0, 5.0, 2.0};
  ASSERT_GT(meeting.x, 10.0);
  EXPECT_TRUE(planner.trajectory_collides(kept, std::vector<Obstacle>{meeting}));
  // A car on the path that drives away faster than the ego: where it is now the ego passes later, but by
  // then it is gone, so the check must predict it (a check at its current position would collide).
  const Obstacle leaving{20.0, last.y, 0.0, 45.0, 5.0, 2.0};
  EXPECT_FALSE(planner.trajectory_collides(kept, std::vector<Obstacle>{leaving}));
  Obstacle beside = meeting;  // one lane over (4 m): clear of the ego box (2 m wide plus the margins)
  beside.y += 4.0;
  EXPECT_FALSE(planner.trajectory_collides(kept, std::vector<Obstacle>{beside}));
  EXPECT_FALSE(planner.trajectory_collides(kept, {}));
}

TEST(Lattice, GuidanceRegionKeepsTheEgoBehindTheLeader) {
  LatticePlanner planner({}, kRoad);
  const SltvBoxRegion region = guidance_like_region(1, 50.0, 20.0);
  const std::vector<Obstacle> obs{{50.0, 4.0, 0.0, 20.0, 5.0, 2.0}};
  Trajectory out;
  const PlanResult r = planner.plan({ego_at(0.0, 1, 25.0), &region, obs, nullptr, 0.0}, out);
  ASSERT_TRUE(r.ok()) << r.reason();
  EXPECT_TRUE(out.end.has_s);
  EXPECT_LE(out.end.s, 50.0 + 20.0 * out.end.t - 5.0);
  EXPECT_DOUBLE_EQ(out.end.l, kRoad.lane_center_l(1));
}

// A cruising ego (22 m/s, no acceleration) in a box bounded only by its reach, as LGL's area on an empty
// road: with the velocity-keeping sample the plan accelerates at once; with end s on the grid only the
// chosen plan accelerates late (re-planned every cycle, the ego stayed at 22 m/s: seed 405, docs/agents.md).
TEST(Lattice, ACruisingEgoInAnOpenBoxAcceleratesAtOnce) {
  auto accel_at_half_second = [](bool velocity_keeping) {
    SltvBoxParams p;
    p.l_band = {kRoad.lane_width, 2 * kRoad.lane_width};
    p.t = {1.0, 4.0, 7};
    p.v = {15.0, 30.0, 7};
    p.min_s_length = 2.0;
    p.s_interval = [](double t, double) { return Interval{0.0, 40.0 * t}; };
    p.velocity_keeping_sample = velocity_keeping;
    const SltvBoxRegion region(p);
    LatticePlanner planner({}, kRoad);
    Trajectory out;
    EXPECT_TRUE(planner.plan({ego_at(0.0, 1, 22.0), &region, {}, nullptr, 0.0}, out).ok());
    for (const TrajectoryPoint& q : out.points)
      if (q.t >= 0.5 - 1e-9) return q.acceleration;
    return 0.0;
  };
  const double with = accel_at_half_second(true), without = accel_at_half_second(false);
  EXPECT_GT(with, 1.0) << "without: " << without;
  EXPECT_LT(without, 0.5 * with) << "with: " << with;
}

TEST(Lattice, DeterministicAndConsistencyPullsTowardsPrevious) {
  std::mt19937_64 rng(3);
  const auto obs = random_traffic(rng, 10);
  const DefaultRegion def(DefaultRegionParams{kRoad});
  LatticePlanner a({}, kRoad), b({}, kRoad);
  Trajectory ta, tb;
  ASSERT_TRUE(a.plan({ego_at(0.0, 1, 25.0), &def, obs, nullptr, 0.0}, ta).ok());
  ASSERT_TRUE(b.plan({ego_at(0.0, 1, 25.0), &def, obs, nullptr, 0.0}, tb).ok());
  ASSERT_EQ(ta.points.size(), tb.points.size());
  for (std::size_t i = 0; i < ta.points.size(); ++i) {
    EXPECT_EQ(ta.points[i].x, tb.points[i].x);
    EXPECT_EQ(ta.points[i].y, tb.points[i].y);
  }
  // A previous plan to lane 2 with a large consistency weight makes the free-road planner follow it
  // instead of keeping lane 1.
  LatticeParams params;
  params.cost.consistency = 50.0;
  LatticePlanner c(params, kRoad);
  Trajectory prev;
  SltvBoxParams to2;
  to2.l_band = {8.0, 12.0};
  const SltvBoxRegion lane2(to2);
  ASSERT_TRUE(c.plan({ego_at(0.0, 1, 30.0), &lane2, {}, nullptr, 0.0}, prev).ok());
  Trajectory now;
  ASSERT_TRUE(c.plan({ego_at(0.0, 1, 30.0), &def, {}, &prev, 0.0}, now).ok());
  EXPECT_DOUBLE_EQ(now.end.l, kRoad.lane_center_l(2));
}

TEST(Lattice, RejectsBadRequests) {
  LatticePlanner planner({}, kRoad);
  Trajectory out;
  EXPECT_THROW(planner.plan({ego_at(0, 1, 20), nullptr, {}, nullptr, 0.0}, out), std::invalid_argument);
  const DefaultRegion def(DefaultRegionParams{kRoad});
  CartesianState bad = ego_at(0, 1, 20);
  bad.speed = kNaN;
  EXPECT_THROW(planner.plan({bad, &def, {}, nullptr, 0.0}, out), std::invalid_argument);
  LatticeParams p;
  p.dt = 0.0;
  EXPECT_THROW(LatticePlanner(p, kRoad), std::invalid_argument);
}
