// DQN training and evaluation loops (stable-baselines3's OffPolicyAlgorithm.learn order, one env).
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <span>
#include <vector>

#include "lgl/agents/dqn/params.hpp"
#include "lgl/agents/dqn/q_learner.hpp"
#include "lgl/agents/dqn/replay_buffer.hpp"

namespace lgl::agents::dqn {

/// Result of one decision step.
struct EnvStep {
  double reward = 0.0;
  bool terminated = false;  ///< episode ended by the MDP (crash): no bootstrap
  bool truncated = false;   ///< episode ended by the time limit: bootstrapped (SB3 timeout handling)
};

/// A discrete-action episodic environment with a flat float observation.
class Env {
 public:
  virtual ~Env() = default;
  virtual std::size_t observation_size() const = 0;
  virtual int action_count() const = 0;
  /// Starts an episode; writes the first observation.
  virtual void reset(std::uint64_t seed, std::span<float> obs) = 0;
  /// Applies `action` for one decision; writes the next observation.
  virtual EnvStep step(int action, std::span<float> obs) = 0;
};

/// Training-run settings outside the algorithm's hyper-parameters.
struct TrainOptions {
  std::int64_t total_timesteps = 200000;          ///< env steps to reach (also after a resume)
  std::uint64_t seed = 0;                         ///< seeds weights, exploration, sampling, episodes
  std::filesystem::path checkpoint_path;          ///< empty = no checkpoints
  std::int64_t checkpoint_every = 10000;          ///< env steps between checkpoints
  std::int64_t progress_every = 500;              ///< env steps between progress callbacks
  /// A description of the environment (its settings), stored in checkpoints: resume() refuses a checkpoint
  /// trained on another one, and one with another seed (review 30: both were taken silently).
  std::string env;
};

struct TrainProgress {
  std::int64_t step = 0;             ///< env steps done
  std::int64_t total = 0;            ///< planned env steps
  std::int64_t episodes = 0;         ///< episodes finished
  double steps_per_second = 0.0;     ///< since this run (or resume) started [1/s]
  double mean_episode_reward = 0.0;  ///< over the last <= 100 episodes (NaN before the first)
  double epsilon = 0.0;              ///< current exploration rate
  double last_loss = 0.0;            ///< last TD loss (NaN before training)
};

/// Episode seed `index` of a run with seed `seed` (used by training and evaluation alike).
std::uint64_t episode_seed(std::uint64_t seed, std::int64_t index);

/// Owns the learner, the replay buffer and the generators. Per env step, as SB3 with train_freq in
/// steps: act (uniform random before learning_starts, else epsilon-greedy), step, store (done =
/// terminated only), count, hard/polyak target update every target_update_interval steps, update
/// epsilon, reset on episode end, then train gradient_steps times every train_freq steps once
/// num_timesteps > learning_starts and the buffer holds more than learning_starts transitions.
class DqnTrainer {
 public:
  DqnTrainer(Env& env, const DqnParams& p, const TrainOptions& o);
  /// Restores networks, optimizer, counters and generators from a checkpoint; the replay buffer
  /// starts empty (checkpoints are replay-free) and the interrupted episode is not resumed.
  void resume(const std::filesystem::path& checkpoint);

  /// Runs until total_timesteps env steps are done (or `max_steps` more, if given).
  void learn(const std::function<void(const TrainProgress&)>& on_progress = {},
             std::optional<std::int64_t> max_steps = std::nullopt);

  const QLearner& learner() const { return learner_; }
  QLearner& learner() { return learner_; }
  const ReplayBuffer& buffer() const { return buffer_; }
  const TrainerState& state() const { return state_; }
  double epsilon() const { return epsilon_; }
  void save_checkpoint(const std::filesystem::path& path) const;

 private:
  Env& env_;
  DqnParams params_;
  TrainOptions opts_;
  QLearner learner_;
  ReplayBuffer buffer_;
  Rng rng_;
  TrainerState state_;
  double epsilon_ = 0.0;  // SB3 starts at 0 and only sets it after the first step
  double last_loss_;
  std::vector<float> obs_, next_obs_;
  ReplayBatch batch_;
  bool need_reset_ = true;
  double episode_return_ = 0.0;
};

/// Greedy evaluation of one episode (deterministic=True in SB3 terms).
struct EpisodeResult {
  double total_reward = 0.0;
  int steps = 0;
  bool terminated = false;  ///< ended by a crash
};
EpisodeResult run_greedy_episode(const QLearner& q, Env& env, std::uint64_t seed, int max_steps = 100000);
/// A uniform-random policy episode (the untrained baseline of the learning check).
EpisodeResult run_random_episode(Env& env, std::uint64_t seed, Rng& rng, int max_steps = 100000);

}  // namespace lgl::agents::dqn
