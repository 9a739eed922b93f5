#include "lgl/agents/highway_reward.hpp"

#include <algorithm>
#include <cmath>

#include "lgl/util/error.hpp"

namespace lgl::agents {
namespace {
// HighwayEnv's utils.lmap, same operation order.
double lmap(double v, double x0, double x1, double y0, double y1) {
  return y0 + (v - x0) * (y1 - y0) / (x1 - x0);
}
}  // namespace

HighwayRewardTerms highway_reward_terms(const HighwayRewardInput& in, const HighwayRewardParams& p) {
  if (in.lanes_count < 1) throw InputError("highway reward: lanes_count must be >= 1");
  if (!std::isfinite(in.forward_speed)) throw InputError("highway reward: forward speed is not finite");
  HighwayRewardTerms t;
  t.collision = in.crashed ? 1.0 : 0.0;
  t.right_lane = static_cast<double>(in.lane) / std::max(in.lanes_count - 1, 1);
  t.high_speed = std::clamp(lmap(in.forward_speed, p.speed_min, p.speed_max, 0.0, 1.0), 0.0, 1.0);
  t.on_road = in.on_road ? 1.0 : 0.0;
  return t;
}

double highway_reward(const HighwayRewardInput& in, const HighwayRewardParams& p) {
  const HighwayRewardTerms t = highway_reward_terms(in, p);
  double r = p.collision_reward * t.collision + p.right_lane_reward * t.right_lane +
             p.high_speed_reward * t.high_speed;
  if (p.normalize) r = lmap(r, p.collision_reward, p.high_speed_reward + p.right_lane_reward, 0.0, 1.0);
  return r * t.on_road;
}

}  // namespace lgl::agents
