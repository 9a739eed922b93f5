// A DQN small enough to train in a test: a 32x32 net that starts learning after 20 steps.
#pragma once

#include "lgl/agents/dqn/params.hpp"

namespace lgl::agents::dqn::test {

inline DqnParams small_params() {
  DqnParams p;
  p.net_arch = {32, 32};
  p.learning_starts = 20;
  p.buffer_size = 500;
  p.target_update_interval = 7;
  return p;
}

}  // namespace lgl::agents::dqn::test
