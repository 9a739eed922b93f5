// DQN hyper-parameters (stable-baselines3 DQN semantics, highway-v0 values); see docs/dqn.md.
#pragma once

#include <cstdint>
#include <vector>

namespace lgl::agents::dqn {

/// Every value and its source is listed in docs/dqn.md. "SB3" = stable-baselines3 DQN default,
/// "HE" = the HighwayEnv/SB3 highway-v0 example (also the authors' commented-out configuration).
struct DqnParams {
  std::vector<int> net_arch{256, 256};  ///< hidden layer widths, ReLU (HE)
  double learning_rate = 5e-4;          ///< Adam step size, constant (HE)
  double adam_beta1 = 0.9;              ///< torch.optim.Adam default (SB3 passes no optimizer kwargs)
  double adam_beta2 = 0.999;            ///< torch.optim.Adam default
  double adam_eps = 1e-8;               ///< torch.optim.Adam default
  int buffer_size = 15000;              ///< replay capacity [transitions] (HE)
  int learning_starts = 200;            ///< random actions and no training before this many steps (HE)
  int batch_size = 32;                  ///< minibatch size (HE)
  double tau = 1.0;                     ///< target update coefficient, 1 = hard copy (SB3)
  double gamma = 0.8;                   ///< discount per decision (HE)
  int train_freq = 1;                   ///< train every this many env steps (HE)
  int gradient_steps = 1;               ///< gradient steps per training round (HE)
  int target_update_interval = 50;      ///< env steps between target updates (HE)
  double exploration_fraction = 0.7;    ///< share of total steps over which epsilon decays (HighwayEnv's
                                        ///< DQN notebook; the authors' configuration sets none: SB3's 0.1)
  double exploration_initial_eps = 1.0; ///< epsilon at step 0 (SB3)
  double exploration_final_eps = 0.05;  ///< epsilon after the decay (SB3)
  double max_grad_norm = 10.0;          ///< global gradient-norm clip (SB3)
};

/// Throws lgl::InputError naming the first invalid field.
void validate(const DqnParams& p);

/// SB3's get_linear_fn on progress = step / total_steps: linear from initial to final epsilon over
/// the first exploration_fraction of training, final afterwards. `step` = env steps already done.
double exploration_rate(std::int64_t step, std::int64_t total_steps, const DqnParams& p);

}  // namespace lgl::agents::dqn
