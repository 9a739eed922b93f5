#include "lgl/agents/dqn/dqn_agent.hpp"

#include <algorithm>
#include <chrono>

#include "lgl/agents/perception.hpp"
#include "lgl/util/error.hpp"

namespace lgl::agents::dqn {

DqnAgent::DqnAgent(std::shared_ptr<const QLearner> q, const KinematicsParams& obs)
    : q_(std::move(q)), obs_params_(obs), features_(kinematics_size(obs)) {
  if (!q_ || q_->obs_dim() != features_.size() || q_->n_actions() != 5)
    throw InputError("DQN agent: the model does not take the 5x5 Kinematics observation and 5 meta actions");
}

void DqnAgent::reset() {
  counters_ = {};
  step_ = {};
}

sim::EgoCommand DqnAgent::act(const sim::Observation& o) {
  check_observation(o);
  const auto t0 = std::chrono::steady_clock::now();
  others_.resize(o.others.size());
  for (std::size_t i = 0; i < others_.size(); ++i) {
    const auto& v = o.others[i];
    others_[i] = {v.x, v.y, v.speed, v.heading};
  }
  kinematics_observation({o.ego.x, o.ego.y, o.ego.speed, o.ego.heading}, others_, o.road.lanes, obs_params_, features_);
  const int a = q_->greedy_action(features_);
  const auto action = static_cast<sim::MetaAction>(a);
  step_ = {};
  int lane = o.ego_target_lane;
  if (action == sim::MetaAction::LaneLeft) lane = std::max(0, lane - 1);
  if (action == sim::MetaAction::LaneRight) lane = std::min(o.road.lanes - 1, lane + 1);
  step_.target_lane = lane;
  ++counters_.cycles;
  if (action == sim::MetaAction::LaneLeft || action == sim::MetaAction::LaneRight) ++counters_.lane_change_commands;
  counters_.cycle_ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  return sim::EgoCommand::meta_action(action);
}

}  // namespace lgl::agents::dqn
