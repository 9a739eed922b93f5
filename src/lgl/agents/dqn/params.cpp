#include "lgl/agents/dqn/params.hpp"

#include <cmath>
#include <string>

#include "lgl/util/error.hpp"

namespace lgl::agents::dqn {

void validate(const DqnParams& p) {
  auto fail = [](const std::string& what) { throw InputError("DQN parameters: " + what); };
  if (p.net_arch.empty()) fail("net_arch must have at least one hidden layer");
  for (int w : p.net_arch)
    if (w < 1) fail("net_arch widths must be >= 1");
  if (!(p.learning_rate > 0.0)) fail("learning_rate must be > 0");
  if (p.batch_size < 1) fail("batch_size must be >= 1");
  if (p.learning_starts < 0) fail("learning_starts must be >= 0");
  if (p.buffer_size <= p.learning_starts || p.buffer_size < p.batch_size)
    fail("buffer_size must exceed learning_starts and batch_size");
  if (!(p.tau > 0.0 && p.tau <= 1.0)) fail("tau must be in (0, 1]");
  if (!(p.gamma >= 0.0 && p.gamma <= 1.0)) fail("gamma must be in [0, 1]");
  if (p.train_freq < 1 || p.gradient_steps < 1) fail("train_freq and gradient_steps must be >= 1");
  if (p.target_update_interval < 1) fail("target_update_interval must be >= 1");
  if (!(p.exploration_fraction > 0.0 && p.exploration_fraction <= 1.0))
    fail("exploration_fraction must be in (0, 1]");
  if (!(p.max_grad_norm > 0.0)) fail("max_grad_norm must be > 0");
}

double exploration_rate(std::int64_t step, std::int64_t total_steps, const DqnParams& p) {
  const double progress = static_cast<double>(step) / static_cast<double>(total_steps);
  if (progress > p.exploration_fraction) return p.exploration_final_eps;
  return p.exploration_initial_eps +
         progress * (p.exploration_final_eps - p.exploration_initial_eps) / p.exploration_fraction;
}

}  // namespace lgl::agents::dqn
