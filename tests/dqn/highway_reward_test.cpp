#include <gtest/gtest.h>

#include <cmath>

#include "lgl/agents/highway_reward.hpp"
#include "lgl/util/error.hpp"

using lgl::agents::highway_reward;
using lgl::agents::highway_reward_terms;
using lgl::agents::HighwayRewardInput;
using lgl::agents::HighwayRewardParams;

// Values from the HighwayEnv reference (§10): R = (-crashed + 0.1 lane/3 + 0.4 high_speed + 1) / 1.5.
TEST(HighwayReward, ReferenceExamples) {
  EXPECT_NEAR(highway_reward({true, 3, 4, 31.0, true}), 1.0 / 3.0, 1e-12);   // crashed, rightmost, >= 30
  EXPECT_NEAR(highway_reward({false, 3, 4, 30.0, true}), 1.0, 1e-12);        // alive, rightmost, 30
  EXPECT_NEAR(highway_reward({false, 0, 4, 18.0, true}), 2.0 / 3.0, 1e-12);  // alive, leftmost, <= 20
}

// HighwayEnv (run): target lane 2 of 4, v = 25, psi = 0.066813 (frame 15 of the reference lane
// change) -> high_speed 0.494422, R 0.842957.
TEST(HighwayReward, MatchesHighwayEnvRun) {
  const HighwayRewardInput in{false, 2, 4, 25.0 * std::cos(0.066813), true};
  EXPECT_NEAR(highway_reward_terms(in).high_speed, 0.494422, 1e-6);
  EXPECT_NEAR(highway_reward(in), 0.842957, 1e-6);
}

TEST(HighwayReward, HandComputedMidValues) {
  // lane 1 of 4, 25 m/s: raw = 0.1/3 + 0.4*0.5 = 0.2333..., R = 1.2333.../1.5 = 0.82222...
  EXPECT_NEAR(highway_reward({false, 1, 4, 25.0, true}), (0.1 / 3.0 + 0.2 + 1.0) / 1.5, 1e-12);
  // One lane: max(n - 1, 1) = 1 keeps the lane term finite.
  EXPECT_NEAR(highway_reward_terms({false, 0, 1, 25.0, true}).right_lane, 0.0, 0.0);
  // Unnormalised: the raw weighted sum.
  HighwayRewardParams raw;
  raw.normalize = false;
  EXPECT_NEAR(highway_reward({true, 2, 3, 27.0, true}, raw), -1.0 + 0.1 + 0.4 * 0.7, 1e-12);
}

TEST(HighwayReward, OffRoadIsZero) {
  EXPECT_EQ(highway_reward({false, 3, 4, 30.0, false}), 0.0);
}

TEST(HighwayReward, BadInputThrows) {
  EXPECT_THROW(highway_reward({false, 0, 4, NAN, true}), lgl::InputError);
  EXPECT_THROW(highway_reward({false, 0, 0, 25.0, true}), lgl::InputError);
}
