// highway-v0's per-decision reward (collision, right lane, high speed, normalisation), pure function.
#pragma once

namespace lgl::agents {

/// highway-v0 reward weights. lane_change_reward (0 in highway-v0) is absent on purpose: HighwayEnv
/// never produces a term by that name, so its weight has no effect there either.
struct HighwayRewardParams {
  double collision_reward = -1.0;   ///< weight of "ego crashed"
  double right_lane_reward = 0.1;   ///< weight of lane / (lanes_count - 1)
  double high_speed_reward = 0.4;   ///< weight of the mapped forward speed
  double speed_min = 20.0;          ///< forward speed mapped to 0 [m/s]
  double speed_max = 30.0;          ///< forward speed mapped to 1 [m/s]
  bool normalize = true;            ///< map [collision, high_speed + right_lane] onto [0, 1]
};

/// The ego's state after a decision, as the reward sees it.
struct HighwayRewardInput {
  bool crashed = false;         ///< ego has collided
  int lane = 0;                 ///< ego's *target* lane index (0 = leftmost), as HighwayEnv's MDPVehicle
  int lanes_count = 4;          ///< lanes on the road
  double forward_speed = 0.0;   ///< v cos(heading) [m/s]
  bool on_road = true;          ///< ego on a lane; the reward is 0 off-road
};

/// The individual reward terms (info["rewards"] in HighwayEnv).
struct HighwayRewardTerms {
  double collision = 0.0;   ///< 1 if crashed
  double right_lane = 0.0;  ///< lane / max(lanes_count - 1, 1)
  double high_speed = 0.0;  ///< clip(lmap(forward speed, [speed_min, speed_max], [0, 1]), 0, 1)
  double on_road = 1.0;     ///< 1 if on the road
};

HighwayRewardTerms highway_reward_terms(const HighwayRewardInput& in, const HighwayRewardParams& p = {});

/// Weighted sum of the terms, normalised if p.normalize (not clipped), times on_road.
/// Throws lgl::InputError on a non-finite speed or lanes_count < 1.
double highway_reward(const HighwayRewardInput& in, const HighwayRewardParams& p = {});

}  // namespace lgl::agents
