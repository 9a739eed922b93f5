#include "lgl/agents/dqn/replay_buffer.hpp"

#include <algorithm>
#include <string>

#include "lgl/util/error.hpp"

namespace lgl::agents::dqn {

ReplayBuffer::ReplayBuffer(std::size_t capacity, std::size_t obs_dim)
    : capacity_(capacity), obs_dim_(obs_dim) {
  if (capacity == 0 || obs_dim == 0) throw InputError("replay buffer: capacity and obs_dim must be >= 1");
  obs_.resize(capacity * obs_dim);
  next_obs_.resize(capacity * obs_dim);
  rewards_.resize(capacity);
  dones_.resize(capacity);
  actions_.resize(capacity);
}

void ReplayBuffer::add(std::span<const float> obs, int action, float reward, std::span<const float> next_obs,
                       bool done) {
  if (obs.size() != obs_dim_ || next_obs.size() != obs_dim_)
    throw InputError("replay buffer: observation has " + std::to_string(obs.size()) + " floats, expected " +
                     std::to_string(obs_dim_));
  std::copy(obs.begin(), obs.end(), obs_.begin() + static_cast<std::ptrdiff_t>(pos_ * obs_dim_));
  std::copy(next_obs.begin(), next_obs.end(), next_obs_.begin() + static_cast<std::ptrdiff_t>(pos_ * obs_dim_));
  actions_[pos_] = action;
  rewards_[pos_] = reward;
  dones_[pos_] = done ? 1.0f : 0.0f;
  if (++pos_ == capacity_) {
    pos_ = 0;
    full_ = true;
  }
}

void ReplayBuffer::sample(std::size_t batch, Rng& rng, ReplayBatch& out) const {
  const std::size_t n = size();
  if (n == 0) throw InputError("replay buffer: cannot sample from an empty buffer");
  out.size = batch;
  out.obs_dim = obs_dim_;
  out.obs.resize(batch * obs_dim_);
  out.next_obs.resize(batch * obs_dim_);
  out.actions.resize(batch);
  out.rewards.resize(batch);
  out.dones.resize(batch);
  out.slots.resize(batch);
  for (std::size_t b = 0; b < batch; ++b) {
    const std::size_t s = uniform_index(rng, n);
    out.slots[b] = s;
    std::copy_n(obs_.begin() + static_cast<std::ptrdiff_t>(s * obs_dim_), obs_dim_,
                out.obs.begin() + static_cast<std::ptrdiff_t>(b * obs_dim_));
    std::copy_n(next_obs_.begin() + static_cast<std::ptrdiff_t>(s * obs_dim_), obs_dim_,
                out.next_obs.begin() + static_cast<std::ptrdiff_t>(b * obs_dim_));
    out.actions[b] = actions_[s];
    out.rewards[b] = rewards_[s];
    out.dones[b] = dones_[s];
  }
}

}  // namespace lgl::agents::dqn
