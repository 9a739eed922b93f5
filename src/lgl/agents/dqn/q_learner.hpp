// The DQN learner: Q network, target network and Adam, behind a torch-free interface (pimpl), so
// that libtorch's headers are compiled in one translation unit only (q_learner.cpp).
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "lgl/agents/dqn/params.hpp"
#include "lgl/agents/dqn/replay_buffer.hpp"

namespace lgl::agents::dqn {

/// Everything a checkpoint holds besides networks and optimizer (no replay buffer).
struct TrainerState {
  std::int64_t num_timesteps = 0;      ///< env steps done
  std::int64_t total_timesteps = 0;    ///< planned env steps (drives the epsilon schedule)
  std::int64_t n_updates = 0;          ///< gradient steps done
  std::int64_t target_updates = 0;     ///< target network updates done
  std::int64_t episodes = 0;           ///< episodes finished
  std::uint64_t seed = 0;              ///< training seed
  std::string rng_state;               ///< std::mt19937_64 state (operator<<)
  std::vector<double> recent_rewards;  ///< returns of the last <= 100 episodes
  std::string env;                     ///< the environment trained on (TrainOptions::env); "" if unknown
};

class QLearner {
 public:
  /// Builds online and target networks obs_dim -> net_arch (ReLU) -> n_actions. Weights are drawn
  /// from `init_seed` with PyTorch's nn.Linear default ranges (U(+-1/sqrt(fan_in))); target = online.
  QLearner(std::size_t obs_dim, int n_actions, const DqnParams& p, std::uint64_t init_seed);
  ~QLearner();
  QLearner(QLearner&&) noexcept;
  QLearner& operator=(QLearner&&) noexcept;

  std::size_t obs_dim() const;
  int n_actions() const;

  std::vector<float> q_values(std::span<const float> obs) const;         ///< online network
  std::vector<float> target_q_values(std::span<const float> obs) const;  ///< target network
  int greedy_action(std::span<const float> obs) const;                   ///< argmax, first on ties

  /// Huber (smooth L1, beta 1, mean) TD loss of the batch against r + (1 - done) gamma max_a' Q_target.
  double td_loss(const ReplayBatch& batch) const;
  /// One Adam step on td_loss with the gradient norm clipped to max_grad_norm; returns the loss before it.
  double train_step(const ReplayBatch& batch);
  /// target <- tau online + (1 - tau) target (a copy when tau = 1).
  void update_target();

  /// Network only (~300 KB for [256, 256]): dims, net_arch and online weights.
  void save_model(const std::filesystem::path& path) const;
  /// Loads a file from save_model or save_checkpoint; the optimizer is fresh. Throws lgl::InputError.
  static QLearner load_model(const std::filesystem::path& path, const DqnParams& p = {});

  /// Networks, optimizer and `state`, written atomically (lgl::write_file_atomically: a temporary
  /// path + ".tmp.<pid>.<tag>", fsync'd, renamed over `path`).
  void save_checkpoint(const std::filesystem::path& path, const TrainerState& state) const;
  /// A new learner with this one's dimensions and parameters holding the networks and optimizer of a
  /// save_checkpoint file, and the file's state; this learner is unchanged, so that a caller takes the result
  /// only once its own checks passed (DqnTrainer::resume). Throws lgl::InputError.
  std::pair<QLearner, TrainerState> read_checkpoint(const std::filesystem::path& path) const;

 private:
  struct Impl;
  explicit QLearner(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

/// Sets libtorch's intra-op threads (1 recommended: the net is small and the CPU shared).
void set_torch_threads(int n);

}  // namespace lgl::agents::dqn
