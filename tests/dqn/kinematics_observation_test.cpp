#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "lgl/agents/kinematics_observation.hpp"
#include "lgl/util/error.hpp"

using lgl::agents::KinematicsParams;
using lgl::agents::KinematicsVehicle;
using lgl::agents::kinematics_observation;

namespace {
void expect_row(const std::vector<float>& obs, int row, std::vector<double> want) {
  for (int f = 0; f < 5; ++f)
    EXPECT_NEAR(obs[row * 5 + f], want[f], 1e-6) << "row " << row << " feature " << f;
}
}  // namespace

// HighwayEnv (run): ego alone in lane 1 at x = 180.76 (printed rounded; 180.7626 = 0.903813 * 200),
// v = 25 -> row 0 = [1, 0.903813, 0.25, 0.3125, 0].
TEST(KinematicsObservation, EgoAloneMatchesHighwayEnvRun) {
  const auto obs = kinematics_observation({180.7626, 4.0, 25.0, 0.0}, {}, 4);
  ASSERT_EQ(obs.size(), 25u);
  expect_row(obs, 0, {1, 0.903813, 0.25, 0.3125, 0});
  for (int i = 5; i < 25; ++i) EXPECT_EQ(obs[i], 0.0f) << "missing rows are zero rows";
}

// Hand-computed: ranges x +-200, y +-16 (4 lanes), v +-80; others relative to the ego, sorted by |dx|
// with ties in road order, behind-limit -10 m and perception 200 m both strict, then truncated to 4.
TEST(KinematicsObservation, NeighboursSortedFilteredRelativeAndClipped) {
  const KinematicsVehicle ego{250.0, 4.0, 25.0, 0.0};
  const std::vector<KinematicsVehicle> others{
      {500.0, 4.0, 25.0, 0.0},  // D: dx = 250, beyond 200 m
      {280.0, 4.0, 20.0, 0.0},  // A: dx = 30
      {245.0, 8.0, 30.0, 0.0},  // B: dx = -5, ties with G, comes first in road order
      {235.0, 0.0, 25.0, 0.0},  // C: dx = -15, too far behind
      {260.0, 12.0, 25.0, 0.1}, // E: dx = 10, heading 0.1
      {255.0, 0.0, 25.0, 0.0},  // G: dx = 5
      {440.0, 4.0, 25.0, 0.0},  // I: dx = 190, visible but truncated (5th)
      {240.0, 4.0, 25.0, 0.0},  // dx = -10 exactly: excluded (strict)
  };
  const auto obs = kinematics_observation(ego, others, 4);
  expect_row(obs, 0, {1, 1.0 /* 250/200 clipped */, 0.25, 0.3125, 0});
  expect_row(obs, 1, {1, -0.025, 0.25, 0.0625, 0});                                 // B
  expect_row(obs, 2, {1, 0.025, -0.25, 0.0, 0});                                    // G
  expect_row(obs, 3, {1, 0.05, 0.5, 25.0 * (std::cos(0.1) - 1.0) / 80.0, 25.0 * std::sin(0.1) / 80.0});  // E
  expect_row(obs, 4, {1, 0.15, 0.0, -0.0625, 0});                                   // A
}

TEST(KinematicsObservation, PerceptionDistanceIsStrictAndEuclidean) {
  const KinematicsVehicle ego{0.0, 0.0, 25.0, 0.0};
  // (120, 160) is exactly 200 m away: excluded; (119, 160) is 199.4 m: included.
  const std::vector<KinematicsVehicle> others{{120.0, 160.0, 25.0, 0.0}, {119.0, 160.0, 25.0, 0.0}};
  const auto obs = kinematics_observation(ego, others, 4);
  expect_row(obs, 1, {1, 119.0 / 200.0, 1.0 /* 160/16 clipped */, 0, 0});
  expect_row(obs, 2, {0, 0, 0, 0, 0});
}

TEST(KinematicsObservation, ThreeLanesAndNoClip) {
  KinematicsParams p;
  p.clip = false;
  p.vehicles_count = 2;
  const auto obs = kinematics_observation({300.0, 8.0, 20.0, 0.0}, std::vector<KinematicsVehicle>{{310.0, 0.0, 30.0, 0.0}}, 3, p);
  ASSERT_EQ(obs.size(), 10u);
  expect_row(obs, 0, {1, 1.5, 8.0 / 12.0, 0.25, 0});
  expect_row(obs, 1, {1, 0.05, -8.0 / 12.0, 0.125, 0});
}

TEST(KinematicsObservation, BadInputThrows) {
  std::vector<float> wrong(24);
  EXPECT_THROW(kinematics_observation({0, 0, 25, 0}, {}, 4, KinematicsParams{}, wrong), lgl::InputError);
  EXPECT_THROW(kinematics_observation({NAN, 0, 25, 0}, {}, 4), lgl::InputError);
  EXPECT_THROW(kinematics_observation({0, 0, 25, 0}, {}, 0), lgl::InputError);
}
