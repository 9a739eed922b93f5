// The trained DQN as an lgl::agents::Agent: Kinematics observation -> greedy meta action.
#pragma once

#include <memory>
#include <string_view>
#include <vector>

#include "lgl/agents/agent.hpp"
#include "lgl/agents/kinematics_observation.hpp"
#include "lgl/agents/dqn/q_learner.hpp"

namespace lgl::agents::dqn {

/// Acts once per policy step (run the simulator at 1 Hz policy frequency, as trained).
class DqnAgent : public Agent {
 public:
  explicit DqnAgent(std::shared_ptr<const QLearner> q, const KinematicsParams& obs = {});
  void reset() override;
  sim::EgoCommand act(const sim::Observation& observation) override;
  [[nodiscard]] std::string_view name() const override { return "dqn"; }

 private:
  std::shared_ptr<const QLearner> q_;
  KinematicsParams obs_params_;
  std::vector<KinematicsVehicle> others_;
  std::vector<float> features_;
};

}  // namespace lgl::agents::dqn
