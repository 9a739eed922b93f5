// Unit tests of the simulator's building blocks against hand-computed and HighwayEnv-run values.
#include <gtest/gtest.h>

#include <cmath>

#include "lgl/sim/dynamics.hpp"
#include "lgl/sim/simulator.hpp"

namespace {

using namespace lgl::sim;

// The ego alone on a 4-lane road at (x, y) [m], 25 m/s, policy at `policy_frequency` [Hz].
Simulator lone_ego(double x, double y, double policy_frequency) {
  InitialState s;
  s.lanes = 4;
  VehicleInit e;
  e.id = 0; e.is_ego = true; e.x = x; e.y = y; e.speed = 25;
  s.vehicles = {e};
  SimConfig cfg;
  cfg.policy_frequency = policy_frequency;
  Simulator sim(cfg);
  sim.reset(s);
  return sim;
}

TEST(SimMath, WrapToPiUsesFlooredModulo) {
  EXPECT_NEAR(wrap_to_pi(-0.5), -0.5, 1e-15);  // plain fmod would give 2 pi - 0.5 - pi
  EXPECT_NEAR(wrap_to_pi(3 * kPi / 2), -kPi / 2, 1e-12);
  EXPECT_NEAR(wrap_to_pi(-3 * kPi / 2), kPi / 2, 1e-12);
  EXPECT_DOUBLE_EQ(py_mod(-0.25, 1.0), 0.75);
  EXPECT_DOUBLE_EQ(py_mod(0.25, -1.0), -0.75);
}

TEST(SimMath, PyFloorDivIsPythonsFloatFloorDivision) {
  // Python 3: 15 // 0.1 == 149.0, although 15 / 0.1 rounds to 150.0: the double 0.1 is
  // 0.1000000000000000055, fmod(15, 0.1) = 15 - 149 x 0.1 = 0.09999999999999917, (15 - that) / 0.1 = 149.
  EXPECT_EQ(py_floordiv(15.0, 0.1), 149.0);
  EXPECT_EQ(std::floor(15.0 / 0.1), 150.0);
  EXPECT_EQ(py_floordiv(1.0, 0.1), 9.0);  // same reason (1 / 0.1 = 10.0)
  EXPECT_EQ(py_floordiv(15.0, 1.0), 15.0);  // HighwayEnv's 1 Hz: 15 frames per step
  EXPECT_EQ(py_floordiv(15.0, 15.0), 1.0);
  EXPECT_EQ(py_floordiv(15.0, 2.0), 7.0);   // 15 = 7 x 2 + 1
  EXPECT_EQ(py_floordiv(15.0, 4.0), 3.0);
  EXPECT_EQ(py_floordiv(15.0, 7.5), 2.0);   // exact multiple
  EXPECT_EQ(py_floordiv(15.0, 14.9), 1.0);
  EXPECT_EQ(py_floordiv(1000.0, 0.001), 999999.0);  // Python; floor(1000 / 0.001) = 1e6
  // floored towards -inf, signs as Python: -7 // 2 == -4, 7 // -2 == -4, -0.5 // 2 == -1.0
  EXPECT_EQ(py_floordiv(-7.0, 2.0), -4.0);
  EXPECT_EQ(py_floordiv(7.0, -2.0), -4.0);
  EXPECT_EQ(py_floordiv(-0.5, 2.0), -1.0);
  EXPECT_EQ(py_floordiv(0.5, 2.0), 0.0);
}

TEST(SimMath, NotZeroSignRule) {
  EXPECT_EQ(not_zero(0.5), 0.5);
  EXPECT_EQ(not_zero(0.0), 0.01);
  EXPECT_EQ(not_zero(0.01), 0.01);    // |x| > eps is strict
  EXPECT_EQ(not_zero(-0.005), -0.01);
}

TEST(SimBicycle, StraightLineIsExactEuler) {
  Kinematics k{10.0, 4.0, 0.0, 20.0};
  bicycle_step(k, 3.0, 0.0, 0.1);
  EXPECT_DOUBLE_EQ(k.x, 12.0);
  EXPECT_DOUBLE_EQ(k.y, 4.0);
  EXPECT_DOUBLE_EQ(k.speed, 20.3);  // 20 + 3 * 0.1
  EXPECT_DOUBLE_EQ(k.heading, 0.0);
}

TEST(SimBicycle, SteeringHandComputed) {
  // delta = 0.2: tan 0.2 = 0.2027100355, beta = atan(0.1013550178) = 0.1010100526 rad.
  // Position uses the old heading + beta; heading rate = v sin(beta) / 2.5 = 10 * 0.1008384 / 2.5.
  Kinematics k{0.0, 0.0, 0.0, 10.0};
  bicycle_step(k, 0.0, 0.2, 0.5);
  EXPECT_NEAR(k.x, 5.0 * 0.994903, 1e-6);     // cos(beta) = 0.9949030
  EXPECT_NEAR(k.y, 5.0 * 0.1008384, 1e-6);    // sin(beta) = 0.1008384
  EXPECT_NEAR(k.heading, 0.5 * 10.0 * 0.1008384 / 2.5, 1e-6);
  EXPECT_DOUBLE_EQ(k.speed, 10.0);
}

TEST(SimIdm, WorkedExampleFromHighwayEnv) {
  // Follower v = 25 (target 25), leader 50 m ahead at 20 m/s: d* = 10 + 37.5 + 25*5/(2 sqrt 15).
  const IdmParams p;
  EXPECT_NEAR(idm_desired_gap(p, 25.0, 5.0), 63.637431, 1e-6);
  EXPECT_NEAR(idm_acceleration(p, 4.0, 25.0, 25.0, true, 50.0, 5.0), -4.859667, 1e-6);
  // Free road below the target: 3 (1 - (20/25)^4) = 3 * 0.5904.
  EXPECT_NEAR(idm_acceleration(p, 4.0, 20.0, 25.0, false, 0, 0), 1.7712, 1e-12);
  // Target speed 0 (a plain Vehicle in HighwayEnv) is replaced by 0.01: hugely negative.
  EXPECT_LT(idm_acceleration(p, 4.0, 25.0, 0.0, false, 0, 0), -1e13);
}

TEST(SimIdm, SimulatorAppliesIdmAndClip) {
  // One-lane road: IDM follower behind a leader (same numbers); one frame changes the follower's
  // speed by acc * dt. The leader (target = own speed, free road) keeps its speed exactly.
  InitialState s;
  s.lanes = 1;
  VehicleInit f;
  f.id = 1; f.x = 0; f.y = 0; f.speed = 25; f.delta = 4; f.timer = 0.5;
  VehicleInit l = f;
  l.id = 2; l.x = 50; l.speed = 20;
  VehicleInit e;  // ego far behind (an ego ahead would be the leader's leader)
  e.id = 0; e.is_ego = true; e.x = -500; e.speed = 25;
  s.vehicles = {e, f, l};
  Simulator sim;
  sim.reset(s);
  sim.step_frame(nullptr);
  const Observation o = sim.observe();
  EXPECT_NEAR(o.others[0].speed, 25.0 - 4.859667 / 15.0, 1e-6);
  EXPECT_DOUBLE_EQ(o.others[1].speed, 20.0);
  // 20 m gap: IDM asks for far less than -6 m/s^2, the command is clipped to -6.
  s.vehicles[2].x = 20;
  sim.reset(s);
  sim.step_frame(nullptr);
  EXPECT_NEAR(sim.observe().others[0].speed, 25.0 - 6.0 / 15.0, 1e-12);
}

// One IDM car A in lane 1 of 3 lanes, x = 0, v = 25, target 25, delta 4, timer > 1 (decides now),
// with its leader in lane 1 at `lead_x` (v = 25). Returns A's heading after one frame (> 0: right).
double mobil_heading(double lead_x, double timer, double right_blocker_x = -1e9, double ego_x = 5000.0) {
  InitialState s;
  s.lanes = 3;
  VehicleInit a;
  a.id = 1; a.x = 1000; a.y = 4; a.speed = 25; a.delta = 4; a.timer = timer;
  VehicleInit l = a;
  l.id = 2; l.x = 1000 + lead_x; l.timer = 0.0;
  VehicleInit e;  // ego in lane 0, by default far ahead (irrelevant)
  e.id = 0; e.is_ego = true; e.x = ego_x; e.y = 0; e.speed = 25;
  s.vehicles = {e, a, l};
  if (right_blocker_x > -1e8) {
    VehicleInit b = a;
    b.id = 3; b.y = 8; b.x = 1000 + right_blocker_x; b.timer = 0.0;
    s.vehicles.push_back(b);
  }
  Simulator sim;
  sim.reset(s);
  sim.step_frame(nullptr);
  return sim.observe().others[0].heading;
}

TEST(SimMobil, HandComputedIncentive) {
  // Leader 200 m ahead at equal speed: self_a = -3 (47.5/200)^2 = -0.1692 -> gain 0.169 < 0.2: stay.
  EXPECT_EQ(mobil_heading(200.0, 1.01), 0.0);
  // Leader 150 m ahead: self_a = -3 (47.5/150)^2 = -0.3008 -> gain 0.301 >= 0.2: change.
  // Both sides are free and pass; the right lane is evaluated last and wins (heading > 0).
  EXPECT_GT(mobil_heading(150.0, 1.01), 0.0);
}

TEST(SimMobil, TimerComparisonIsStrict) {
  EXPECT_EQ(mobil_heading(150.0, 1.0), 0.0);  // 1.0 < timer is false: no decision this frame
}

TEST(SimMobil, SafetyCriterionRejectsRightLane) {
  // A car in the right lane 8 m behind would have to brake at
  // 3 (1 - 1) - 3 ((10 + 37.5) / 8)^2 << -2 m/s^2, so only the left lane is accepted.
  EXPECT_LT(mobil_heading(150.0, 1.01, -8.0), 0.0);
}

TEST(SimMobil, ContinuousEgoBehindBlocksChangesIntoItsLane) {
  // HighwayEnv quirk: the ContinuousAction ego is a plain Vehicle without target_speed, so IDM
  // predicts its acceleration with v0 = not_zero(0) = 0.01 -> hugely negative -> "unsafe".
  // With the ego 900 m behind in lane 0 and the right lane blocked, A stays in its lane.
  EXPECT_EQ(mobil_heading(150.0, 1.01, -8.0, 100.0), 0.0);
  EXPECT_LT(mobil_heading(150.0, 1.01, -8.0, 5000.0), 0.0);  // ego elsewhere: the left lane is taken
}

TEST(SimCollision, TouchingCountsApartDoesNot) {
  const Polygon a = vehicle_polygon(0, 0, 0, 5, 2);
  const Polygon touching = vehicle_polygon(5, 0, 0, 5, 2);
  EXPECT_TRUE(polygons_intersecting(a, touching, 0, 0, 0, 0).intersecting);
  const Polygon apart = vehicle_polygon(5.000001, 0, 0, 5, 2);
  const CollisionTest t = polygons_intersecting(a, apart, 0, 0, 0, 0);
  EXPECT_FALSE(t.intersecting);
  EXPECT_FALSE(t.will_intersect);
  const Polygon side = vehicle_polygon(0, 2.0, 0, 5, 2);  // side by side, touching long edges
  EXPECT_TRUE(polygons_intersecting(a, side, 0, 0, 0, 0).intersecting);
  EXPECT_FALSE(polygons_intersecting(a, vehicle_polygon(0, 2.01, 0, 5, 2), 0, 0, 0, 0).intersecting);
}

TEST(SimCollision, RotatedRectangles) {
  // B rotated 90 degrees: its half-extent along x is 1 m, so centres 3.5 m apart touch (2.5 + 1).
  const Polygon a = vehicle_polygon(0, 0, 0, 5, 2);
  EXPECT_TRUE(polygons_intersecting(a, vehicle_polygon(3.4, 0, kPi / 2, 5, 2), 0, 0, 0, 0).intersecting);
  EXPECT_FALSE(polygons_intersecting(a, vehicle_polygon(3.6, 0, kPi / 2, 5, 2), 0, 0, 0, 0).intersecting);
  // 45 degrees: B's corner (-2.5, +1) sits at (-(2.5 + 1) sin45, -(2.5 - 1) sin45) from its centre, so
  // with the centre at y = 1.5 sin45 the corner tip lies on A's axis and touches A's front edge x = 2.5
  // when the centre is at x = 2.5 + 3.5 sin45.
  const double s45 = std::sin(kPi / 4);
  const double cy = 1.5 * s45;
  const double cx = 2.5 + 3.5 * s45;
  EXPECT_TRUE(polygons_intersecting(a, vehicle_polygon(cx - 1e-6, cy, kPi / 4, 5, 2), 0, 0, 0, 0).intersecting);
  EXPECT_FALSE(polygons_intersecting(a, vehicle_polygon(cx + 1e-6, cy, kPi / 4, 5, 2), 0, 0, 0, 0).intersecting);
  // The same corner 1e-6 beside A's edge line y = 1 + ... misses when moved up by more than A's half width.
  EXPECT_FALSE(polygons_intersecting(a, vehicle_polygon(cx - 1e-6, cy + 1.01, kPi / 4, 5, 2), 0, 0, 0, 0).intersecting);
}

TEST(SimCollision, SweptTestGivesTranslationAwayFromB) {
  // A at 0 moving +2 m, B at 6.5 moving +4/3 m: overlap after the sweep = 5 - (6.5 - 2/3) ... = 0.5 m.
  const Polygon a = vehicle_polygon(0, 0, 0, 5, 2);
  const Polygon b = vehicle_polygon(5.5, 0, 0, 5, 2);
  const CollisionTest t = polygons_intersecting(a, b, 2.0, 0.0, 4.0 / 3.0, 0.0);
  EXPECT_FALSE(t.intersecting);
  EXPECT_TRUE(t.will_intersect);
  EXPECT_NEAR(t.tx, -(2.0 - 4.0 / 3.0 - 0.5), 1e-12);  // pushes A backwards by the overlap
  EXPECT_NEAR(t.ty, 0.0, 1e-12);
}

TEST(SimCollision, ImpactTimingMatchesHighwayEnv) {
  // highway_env.md 7.2 (run): follower x = 0, v = 30; leader x = 6.5, v = 20; dt = 1/15.
  // Frame 2: impacts -/+0.25 set, not crashed; frame 3: both displaced by the impact and crashed.
  InitialState s;
  s.lanes = 1;
  VehicleInit e;
  e.id = 0; e.is_ego = true; e.x = 0; e.speed = 30;
  VehicleInit l;
  l.id = 1; l.x = 6.5; l.speed = 20; l.target_speed = 20; l.timer = 0;
  s.vehicles = {e, l};
  SimConfig cfg;
  cfg.policy_frequency = 15;
  Simulator sim(cfg);
  sim.reset(s);
  const EgoCommand hold = EgoCommand::continuous(0, 0);
  sim.step(hold);
  sim.step(hold);
  EXPECT_FALSE(sim.crashed());
  EXPECT_NEAR(sim.observe().ego.x, 4.0, 1e-12);
  sim.step(hold);
  EXPECT_TRUE(sim.crashed());
  const Observation o = sim.observe();
  EXPECT_NEAR(o.ego.x, 6.0 - 0.25, 1e-9);
  EXPECT_NEAR(o.others[0].x, 6.5 + 4.0 - (-0.25), 1e-9);
  EXPECT_TRUE(o.others[0].crashed);
}

TEST(SimMetaActions, LaneRightResponseMatchesHighwayEnvRun) {
  // highway_env.md 5 (run): ego alone in lane 1, v = 25, LANE_RIGHT at t = 0.
  Simulator sim = lone_ego(180.76, 4, 15);
  const EgoCommand right = EgoCommand::meta_action(MetaAction::LaneRight);
  const EgoCommand idle = EgoCommand::meta_action(MetaAction::Idle);
  struct Ref { int frame; double y, psi, delta; int lane; };
  const Ref refs[] = {{1, 4.224944, 0.089978, 0.265971, 1}, {2, 4.510667, 0.144787, 0.163514, 1},
                      {5, 5.460412, 0.188876, 0.003790, 1}, {8, 6.285619, 0.158324, -0.040296, 2},
                      {15, 7.408175, 0.066813, -0.030731, 2}};
  int f = 0;
  for (const Ref& r : refs) {
    while (f < r.frame) {
      sim.step(f == 0 ? right : idle);
      ++f;
    }
    const Observation o = sim.observe();
    EXPECT_NEAR(o.ego.y, r.y, 1e-6) << "frame " << r.frame;
    EXPECT_NEAR(o.ego.heading, r.psi, 1e-6) << "frame " << r.frame;
    EXPECT_NEAR(o.ego_steering, r.delta, 1e-6) << "frame " << r.frame;
    EXPECT_EQ(o.ego.lane, r.lane) << "frame " << r.frame;
    EXPECT_EQ(o.ego_target_lane, 2);
  }
}

TEST(SimMetaActions, FasterTracksThirtyWithKpOneOverTau) {
  Simulator sim = lone_ego(180.76, 4, 15);
  sim.step(EgoCommand::meta_action(MetaAction::Faster));
  EXPECT_NEAR(sim.observe().ego.speed, 25.555556, 1e-6);
  EXPECT_NEAR(sim.observe().ego_target_speed, 30.0, 0);
  sim.step(EgoCommand::meta_action(MetaAction::Idle));
  EXPECT_NEAR(sim.observe().ego.speed, 26.049383, 1e-6);
  for (int k = 2; k < 15; ++k) sim.step(EgoCommand::meta_action(MetaAction::Idle));
  EXPECT_NEAR(sim.observe().ego.speed, 29.145559, 1e-6);
  // FASTER at the top speed index stays at 30; SLOWER from ~29 (index round(1.83) = 2) -> 25.
  sim.step(EgoCommand::meta_action(MetaAction::Faster));
  EXPECT_EQ(sim.observe().ego_target_speed, 30.0);
  sim.step(EgoCommand::meta_action(MetaAction::Slower));
  EXPECT_EQ(sim.observe().ego_target_speed, 25.0);
}

TEST(SimMetaActions, LaneLeftAtTheEdgeIsANoOp) {
  Simulator sim = lone_ego(180, 0, SimConfig{}.policy_frequency);
  sim.step(EgoCommand::meta_action(MetaAction::LaneLeft));
  EXPECT_EQ(sim.observe().ego_target_lane, 0);
  EXPECT_NEAR(sim.observe().ego.y, 0.0, 1e-12);
}

}  // namespace
