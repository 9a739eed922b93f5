// Independent oracles for the lattice planner: the cost of a returned candidate recomputed from
// docs/planning.md ("Lattice algorithm", "Cost"); a test each for the lateral-acceleration and curvature
// limits, the road edge, the no-reverse rule and the lateral margin, built so that this one rule alone decides
// the outcome; and the low-speed mode's l(s) from rest.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "lgl/planning/lattice.hpp"
#include "lgl/planning/polynomial.hpp"

using namespace lgl::planning;

namespace {

const RoadGeometry kRoad{4, 4.0};  // l = y + 2 (highway_reference_line), s = x; road l in [0, 16]

// A region proposing exactly one end state, so the returned trajectory (if any) is that candidate.
class OneEndRegion final : public SamplingRegion {
 public:
  explicit OneEndRegion(EndState e) : e_(e) {}
  void sample(const PlanningContext&, std::vector<EndStateSample>& out) const override { out.assign(1, e_); }
  [[nodiscard]] bool contains(double, double, double, double) const override { return true; }

 private:
  EndState e_;
};

EndState keep_speed(double T, double l, double v) { return EndState{T, l, v, false, 0.0}; }

PlanStatus plan_one(const LatticeParams& params, const CartesianState& ego, const EndState& end,
                    const std::vector<Obstacle>& obs = {}) {
  LatticePlanner planner(params, kRoad);
  const OneEndRegion region(end);
  Trajectory out;
  return planner.plan({ego, &region, obs, nullptr, 0.0}, out).status;
}

// Integral of p'''(t)^2 over [0, T]: 3-point Gauss-Legendre on 8 pieces (exact for the degree-4
// integrand of a quintic), independent of Polynomial::squared_jerk_integral.
double jerk2_integral(const Polynomial& p, double T) {
  const double x[3] = {-std::sqrt(0.6), 0.0, std::sqrt(0.6)}, w[3] = {5.0 / 9, 8.0 / 9, 5.0 / 9};
  double sum = 0.0;
  const int pieces = 8;
  const double h = T / pieces;
  for (int i = 0; i < pieces; ++i)
    for (int j = 0; j < 3; ++j) {
      const double j3 = p.d3(h * (i + 0.5) + 0.5 * h * x[j]);
      sum += 0.5 * h * w[j] * j3 * j3;
    }
  return sum;
}

// Position of `prev` at absolute time t_abs (linear between samples); false outside its span.
bool prev_xy(const Trajectory& prev, double t_abs, double& x, double& y) {
  const double t = t_abs - prev.t0;
  const auto& p = prev.points;
  for (std::size_t i = 0; i + 1 < p.size(); ++i) {
    if (t >= p[i].t && t <= p[i + 1].t) {
      const double u = (t - p[i].t) / (p[i + 1].t - p[i].t);
      x = p[i].x + u * (p[i + 1].x - p[i].x);
      y = p[i].y + u * (p[i + 1].y - p[i].y);
      return true;
    }
  }
  return false;
}

// The cost oracle of docs/planning.md, "Cost", for a start state given by hand.
struct OracleCase {
  CartesianState ego;  // at plan time; heading, curvature and acceleration nonzero
  double lane_centre;  // centre l of the ego's current lane, by hand
  EndState end;        // the single candidate
};

void check_cost_oracle(const OracleCase& c) {
  LatticeParams params;
  LatticeCostWeights& w = params.cost;  // distinct nonzero weights, so no two terms can be confused
  w.speed = 1.7, w.progress = 23.0, w.lat_offset = 4.0, w.jerk_lat = 2e-3, w.jerk_lon = 3e-3;
  w.time = 0.25, w.consistency = 0.4;
  LatticePlanner planner(params, kRoad);

  // Previous plan: t0 after t_now, samples every 0.2 s for 2 s, so it covers only the plan's
  // samples k = 3..22 (t = 0.3..2.2 s, inside t <= T: docs' "overlap" and "t <= T" agree).
  const double t_now = 7.3;
  Trajectory prev;
  prev.t0 = t_now + 0.25;
  for (int i = 0; i <= 10; ++i) {
    const double t = 0.2 * i;
    prev.points.push_back(TrajectoryPoint{t, c.ego.x + 9.0 + 26.0 * t, 4.0 + 0.5 * t * t, 0, 0, 0, 0, 0, 0});
  }

  const OneEndRegion region(c.end);
  Trajectory out;
  ASSERT_EQ(planner.plan({c.ego, &region, {}, &prev, t_now}, out).status, PlanStatus::kOk);

  // Start state by point-mass kinematics: velocity along the heading, normal acceleration v^2 kappa
  // towards +heading; Frenet frame s = x, l = y + 2.
  const double h = c.ego.heading, v = c.ego.speed, an = v * v * c.ego.curvature;
  const double s0 = c.ego.x, sd0 = v * std::cos(h), sdd0 = c.ego.acceleration * std::cos(h) - an * std::sin(h);
  const double l0 = c.ego.y + 2.0, ld0 = v * std::sin(h), ldd0 = c.ego.acceleration * std::sin(h) + an * std::cos(h);
  const EndState& e = out.end;
  const double T = e.t;
  const Polynomial lat = quintic(l0, ld0, ldd0, e.l, 0.0, 0.0, T);
  const Polynomial lon = e.has_s ? quintic(s0, sd0, sdd0, e.s, e.v, 0.0, T) : quartic(s0, sd0, sdd0, e.v, 0.0, T);

  const double dt = params.dt;
  const double dl0 = l0 - c.lane_centre;
  double sp_num = 0, sp_den = 1e-6, lat_num = 0, lat_den = 1e-6, cons_sum = 0;
  int cons_n = 0, opposite = 0;
  for (int k = 0; k * dt <= T + 1e-9; ++k) {
    const double t = k * dt;
    ASSERT_LT(static_cast<std::size_t>(k), out.points.size());
    ASSERT_NEAR(out.points[k].l, lat.value(t), 1e-9);  // the rebuilt candidate is the returned one
    ASSERT_NEAR(out.points[k].s, lon.value(t), 1e-9);
    sp_num += std::abs(lon.d1(t) - w.target_speed) * t * t;
    sp_den += t * t;
    const double dl = (lat.value(t) - c.lane_centre) / w.lat_offset_scale;
    const double wk = dl * dl0 < 0 ? w.opposite_side_factor : 1.0;
    opposite += wk > 1.0;
    lat_num += wk * dl * dl;
    lat_den += wk * std::abs(dl);
    double px, py;
    if (prev_xy(prev, t_now + t, px, py)) {
      cons_sum += std::hypot(lon.value(t) - px, lat.value(t) - 2.0 - py);
      ++cons_n;
    }
  }
  ASSERT_EQ(cons_n, 20);   // partial overlap: k = 3..22
  ASSERT_GT(opposite, 3);  // some samples on the other side of the lane centre
  const double cost = w.speed * sp_num / sp_den + w.progress / (1.0 + std::max(lon.value(T) - s0, 0.0)) +
                      w.lat_offset * lat_num / lat_den + w.jerk_lat * jerk2_integral(lat, T) +
                      w.jerk_lon * jerk2_integral(lon, T) + w.time * T + w.consistency * cons_sum / cons_n;
  EXPECT_NEAR(out.cost, cost, 1e-9 * cost);
}

}  // namespace

// Cost of a quintic-s candidate far from s = 0, ego 0.7 m right of its lane centre, moving left.
TEST(LatticeOracle, CostOfAFixedSCandidateMatchesTheDocumentedTerms) {
  // l0 = 4.7 + 2 = 6.7 is in lane 1 (4, 8], centre 6; the target l = 2 (lane 0) is on the other side.
  check_cost_oracle({CartesianState{1234.5, 4.7, 0.02, 25.0, 0.5, 0.002}, 6.0, EndState{3.0, 2.0, 27.0, true, 1234.5 + 80.0}});
}

// Cost of a quartic-s (velocity keeping) candidate, ego 0.9 m left of its lane centre, moving right.
TEST(LatticeOracle, CostOfAVelocityKeepingCandidateMatchesTheDocumentedTerms) {
  // l0 = 3.1 + 2 = 5.1 is in lane 1, centre 6 (dl0 = -0.9); the target l = 10 (lane 2) is at +4.
  check_cost_oracle({CartesianState{2345.6, 3.1, -0.01, 24.0, 0.3, -0.001}, 6.0, keep_speed(3.5, 10.0, 28.0)});
}

// A 1 s lane change at 25 m/s breaks only the lateral-acceleration limit.
TEST(LatticeOracle, LateralAccelerationLimitAloneRejects) {
  // Quintic over d = 4 m, T = 1 s: peak l'' = 5.77 d / T^2 = 23 m/s^2 > 8, at s' = 25 m/s, so
  // |v^2 kappa| ~ 23 m/s^2; kappa ~ 23/25^2 = 0.037 < 0.1789; tangential a = l' l''/v <= 4.2 m/s^2
  // (1800 d^2/T^3 max tau^3(1-tau)^3(1-2tau) = 108 m^2/s^3, / v ~ 26 m/s); speed <= 26.1 m/s < 30.5.
  const CartesianState ego{1234.5, 4.0, 0.0, 25.0, 0.0, 0.0};
  const EndState end = keep_speed(1.0, 10.0, 25.0);
  LatticeParams relaxed;
  relaxed.lateral_accel_max = 1e9;
  EXPECT_EQ(plan_one({}, ego, end), PlanStatus::kAllInfeasible);
  EXPECT_EQ(plan_one(relaxed, ego, end), PlanStatus::kOk);
}

// A slow (3 m/s) 2 m lateral move in 2 s breaks only the curvature limit.
TEST(LatticeOracle, CurvatureLimitAloneRejectsAboveMinSpeed) {
  // s' = 3 m/s throughout (> curvature_min_speed = 1); quintic d = 2 m, T = 2 s: peak l'' =
  // 5.77 * 2/4 = 2.89 m/s^2 at tau = 0.21 where l' = 30 tau^2 (1-tau)^2 d/T = 0.83 m/s, v = 3.11:
  // kappa = s' l''/v^3 = 0.29 > 0.1789, but v^2 kappa = s' l''/v <= l'' = 2.89 < 8 m/s^2;
  // tangential a = l' l''/v <= (1800 * 4/8 * 0.0037)/3 = 1.1 m/s^2.
  const CartesianState ego{1234.5, 4.0, 0.0, 3.0, 0.0, 0.0};
  const EndState end = keep_speed(2.0, 8.0, 3.0);
  LatticeParams relaxed;
  relaxed.curvature_max = 1e9;
  EXPECT_EQ(plan_one({}, ego, end), PlanStatus::kAllInfeasible);
  EXPECT_EQ(plan_one(relaxed, ego, end), PlanStatus::kOk);
}

// A gentle move to l = 17 (road is l in [0, 16]) breaks only the road-edge check.
TEST(LatticeOracle, RoadEdgeAloneRejects) {
  // Lane 3 centre l = 14 -> 17 in T = 4 s at 25 m/s: peak l'' = 5.77 * 3/16 = 1.08 m/s^2, so
  // v^2 kappa ~ 1.1 < 8, kappa ~ 1.7e-3, tangential a ~ 0.1 m/s^2; only l > 16 for t > ~3 s fails.
  const CartesianState ego{1234.5, 12.0, 0.0, 25.0, 0.0, 0.0};
  const EndState end = keep_speed(4.0, 17.0, 25.0);
  LatticeParams relaxed;
  relaxed.check_road = false;
  EXPECT_EQ(plan_one({}, ego, end), PlanStatus::kAllInfeasible);
  EXPECT_EQ(plan_one(relaxed, ego, end), PlanStatus::kOk);
}

// Braking from 5 m/s to an end speed of -1 m/s breaks only the no-reverse rule (s' >= 0).
TEST(LatticeOracle, ReversingAloneRejects) {
  // Quartic s' = 5 - 6 (3 tau^2 - 2 tau^3), T = 2 s: s'' >= -1.5 * 6/2 = -4.5 m/s^2 (> -10);
  // l is constant so kappa = 0, speed = |s'| <= 5, and for s' < 0 the tangential a = -s'' <= 4.5 < 6.
  // s' < 0 from tau ~ 0.79 on. Control: the same braking to 0 m/s (s' >= 0 throughout) is ok.
  const LatticeParams params;
  const CartesianState ego{1234.5, 4.0, 0.0, 5.0, 0.0, 0.0};
  EXPECT_EQ(plan_one(params, ego, keep_speed(2.0, 6.0, -1.0)), PlanStatus::kAllInfeasible);
  EXPECT_EQ(plan_one(params, ego, keep_speed(2.0, 6.0, 0.0)), PlanStatus::kOk);
}

// A car alongside, 0.5 m clear of the true ego box, collides only through margin_lat = 1 m.
TEST(LatticeOracle, LateralMarginAloneMakesANeighbourCollide) {
  // Ego y = 4 keeps lane 1 at 20 m/s: true box y in [3, 5], inflated box y in [2, 6]. Neighbour at
  // the same x and speed, y = 6.5, width 2: y in [5.5, 7.5]; gap 0.5 m without margin, overlap 0.5 m with.
  const CartesianState ego{1234.5, 4.0, 0.0, 20.0, 0.0, 0.0};
  const EndState end = keep_speed(4.0, 6.0, 20.0);
  const std::vector<Obstacle> obs{Obstacle{1234.5, 6.5, 0.0, 20.0, 5.0, 2.0}};
  LatticeParams no_margin;
  no_margin.margin_lat = 0.0;
  EXPECT_EQ(plan_one({}, ego, end, obs), PlanStatus::kAllColliding);
  EXPECT_EQ(plan_one(no_margin, ego, end, obs), PlanStatus::kOk);
}

// From rest (at or below curvature_min_speed) the lateral profile is a quintic in s, l = L(s - s0) from
// (l0, 0, 0) to (l, 0, 0) over the path driven (docs/planning.md, step 2): every returned point lies on
// that curve, its heading is the curve's, atan L', and its curvature L'' / (1 + L'^2)^1.5 stays within
// curvature_max. In time the car moved off at an angle (review 24).
TEST(LatticeOracle, FromRestTheLateralProfileIsAQuinticInS) {
  const LatticeParams params;
  LatticePlanner planner(params, kRoad);
  const CartesianState ego{1234.5, 4.0, 0.0, 0.0, 0.0, 0.0};  // l0 = 6, at rest
  const EndState end = keep_speed(4.0, 10.0, 6.0);               // lane 2 in 4 s, at 6 m/s
  const OneEndRegion region(end);
  Trajectory out;
  ASSERT_TRUE(planner.plan({ego, &region, {}, nullptr, 0.0}, out).ok());
  const Polynomial s_of_t = quartic(1234.5, 0.0, 0.0, 6.0, 0.0, 4.0);
  // v = 6 (3 tau^2 - 2 tau^3) has mean 3 m/s: 12 m of path; the shift's peak L'' = 5.77 * 4 / 12^2 = 0.16,
  // and v^2 kappa <= 6^2 * 0.16 = 5.8 m/s^2 (at 8 m/s instead it would pass lateral_accel_max)
  const double path = s_of_t.value(4.0) - 1234.5;
  EXPECT_NEAR(path, 12.0, 1e-9);
  const Polynomial l_of_s = quintic(6.0, 0.0, 0.0, 10.0, 0.0, 0.0, path);
  int turning = 0;
  for (const TrajectoryPoint& q : out.points) {
    if (q.t > 4.0) break;
    const double sigma = q.s - 1234.5;
    EXPECT_NEAR(q.s, s_of_t.value(q.t), 1e-9) << q.t;
    EXPECT_NEAR(q.l, l_of_s.value(sigma), 1e-9) << q.t;
    const double slope = l_of_s.d1(sigma);
    if (q.speed > 1e-6) {
      EXPECT_NEAR(q.heading, std::atan(slope), 1e-9) << q.t;
    }
    EXPECT_LE(std::abs(l_of_s.d2(sigma)) / std::pow(1.0 + slope * slope, 1.5), params.curvature_max) << q.t;
    turning += std::abs(slope) > 0.1;
  }
  EXPECT_GT(turning, 5);  // the check above is not vacuous: the path does turn
  // The same lane change on 6 m of path (ending at 4 m/s): peak L'' = 5.77 * 4 / 36 = 0.64 > curvature_max.
  EXPECT_EQ(plan_one(params, ego, keep_speed(3.0, 10.0, 4.0)), PlanStatus::kAllInfeasible);
  // And a pure sideways move (no path at all) is never feasible.
  EXPECT_EQ(plan_one(params, ego, EndState{3.0, 10.0, 0.0, true, 1234.5}), PlanStatus::kAllInfeasible);
}

