#include "lgl/agents/dqn/highway_env.hpp"

#include <cmath>
#include <string>

#include "lgl/util/error.hpp"

namespace lgl::agents::dqn {
namespace {
KinematicsVehicle to_kinematics(const sim::VehicleState& v) { return {v.x, v.y, v.speed, v.heading}; }
}  // namespace

HighwayRewardInput reward_input(const sim::Observation& o, bool crashed) {
  HighwayRewardInput in;
  in.crashed = crashed;
  in.lane = o.ego_target_lane;
  in.lanes_count = o.road.lanes;
  in.forward_speed = o.ego.speed * std::cos(o.ego.heading);
  // HighwayEnv on_road: on_lane(position) of the closest lane, margin 0: |r| <= w/2, -5 <= s < L + 5.
  const double half = o.road.lane_width / 2.0;
  in.on_road = o.ego.y >= -half && o.ego.y <= o.road.lane_center_y(o.road.lanes - 1) + half &&
               o.ego.x >= -5.0 && o.ego.x < o.road.length + 5.0;
  return in;
}

HighwayDqnEnv::HighwayDqnEnv(const sim::SimConfig& config, const KinematicsParams& obs,
                             const HighwayRewardParams& reward)
    : sim_(config), obs_params_(obs), reward_params_(reward) {}

void HighwayDqnEnv::write_observation(std::span<float> obs) {
  sim_.observe(snapshot_);
  others_.resize(snapshot_.others.size());
  for (std::size_t i = 0; i < others_.size(); ++i) others_[i] = to_kinematics(snapshot_.others[i]);
  kinematics_observation(to_kinematics(snapshot_.ego), others_, snapshot_.road.lanes, obs_params_, obs);
}

void HighwayDqnEnv::reset(std::uint64_t seed, std::span<float> obs) {
  sim_.reset(seed);
  write_observation(obs);
}

EnvStep HighwayDqnEnv::step(int action, std::span<float> obs) {
  if (action < 0 || action >= action_count())
    throw InputError("DQN env: action " + std::to_string(action) + " is not in 0..4");
  sim_.step(sim::EgoCommand::meta_action(static_cast<sim::MetaAction>(action)));
  write_observation(obs);
  EnvStep s;
  s.reward = current_reward();
  s.terminated = sim_.crashed();
  s.truncated = sim_.truncated();
  return s;
}

double HighwayDqnEnv::current_reward() const {
  return highway_reward(reward_input(snapshot_, sim_.crashed()), reward_params_);
}

}  // namespace lgl::agents::dqn
