// The lgl highway simulator as a DQN environment: highway-v0's DiscreteMetaAction, Kinematics
// observation and reward on top of lgl::sim::Simulator.
#pragma once

#include <vector>

#include "lgl/agents/highway_reward.hpp"
#include "lgl/agents/kinematics_observation.hpp"
#include "lgl/agents/dqn/trainer.hpp"
#include "lgl/sim/simulator.hpp"

namespace lgl::agents::dqn {

class HighwayDqnEnv : public Env {
 public:
  explicit HighwayDqnEnv(const sim::SimConfig& config, const KinematicsParams& obs = {},
                         const HighwayRewardParams& reward = {});

  std::size_t observation_size() const override { return kinematics_size(obs_params_); }
  int action_count() const override { return 5; }  ///< 0 LANE_LEFT, 1 IDLE, 2 LANE_RIGHT, 3 FASTER, 4 SLOWER
  void reset(std::uint64_t seed, std::span<float> obs) override;
  EnvStep step(int action, std::span<float> obs) override;

  const sim::Simulator& simulator() const { return sim_; }
  /// The reward of the current state (highway_reward on the last observation).
  double current_reward() const;

 private:
  void write_observation(std::span<float> obs);

  sim::Simulator sim_;
  KinematicsParams obs_params_;
  HighwayRewardParams reward_params_;
  sim::Observation snapshot_;
  std::vector<KinematicsVehicle> others_;
};

/// Reward input from a simulator snapshot (target lane, forward speed, on-road test of HighwayEnv).
HighwayRewardInput reward_input(const sim::Observation& o, bool crashed);

}  // namespace lgl::agents::dqn
