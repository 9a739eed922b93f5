// Circular replay buffer with uniform sampling (SB3 ReplayBuffer without optimize_memory_usage).
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "lgl/agents/dqn/rng.hpp"

namespace lgl::agents::dqn {

/// A sampled minibatch, row-major, ready to wrap as tensors.
struct ReplayBatch {
  std::size_t size = 0;
  std::size_t obs_dim = 0;
  std::vector<float> obs;          ///< size x obs_dim
  std::vector<std::int64_t> actions;
  std::vector<float> rewards;
  std::vector<float> next_obs;     ///< size x obs_dim
  std::vector<float> dones;        ///< 1 = terminal (no bootstrap); time-limit ends are stored as 0
  std::vector<std::size_t> slots;  ///< buffer slot of each row (for tests and diagnostics)
};

class ReplayBuffer {
 public:
  ReplayBuffer(std::size_t capacity, std::size_t obs_dim);

  /// Stores one transition, overwriting the oldest once full.
  void add(std::span<const float> obs, int action, float reward, std::span<const float> next_obs, bool done);
  /// `batch` rows drawn uniformly with replacement from the filled slots (np.random.randint(0, size)).
  /// Reuses `out`'s storage. Throws lgl::InputError if the buffer is empty.
  void sample(std::size_t batch, Rng& rng, ReplayBatch& out) const;

  std::size_t size() const { return full_ ? capacity_ : pos_; }
  std::size_t capacity() const { return capacity_; }
  std::size_t obs_dim() const { return obs_dim_; }
  bool full() const { return full_; }
  std::size_t next_slot() const { return pos_; }
  /// Read access to a stored slot (tests).
  std::span<const float> obs_at(std::size_t slot) const { return {obs_.data() + slot * obs_dim_, obs_dim_}; }
  int action_at(std::size_t slot) const { return static_cast<int>(actions_[slot]); }
  float reward_at(std::size_t slot) const { return rewards_[slot]; }
  std::span<const float> next_obs_at(std::size_t slot) const { return {next_obs_.data() + slot * obs_dim_, obs_dim_}; }
  float done_at(std::size_t slot) const { return dones_[slot]; }

 private:
  std::size_t capacity_, obs_dim_;
  std::size_t pos_ = 0;
  bool full_ = false;
  std::vector<float> obs_, next_obs_, rewards_, dones_;
  std::vector<std::int64_t> actions_;
};

}  // namespace lgl::agents::dqn
