#include "lgl/agents/dqn/trainer.hpp"

#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <sstream>

#include <fmt/format.h>

#include "lgl/util/error.hpp"

namespace lgl::agents::dqn {
namespace {
constexpr std::size_t kRewardWindow = 100;  // SB3 stats_window_size
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string rng_to_string(const Rng& rng) {
  std::ostringstream os;
  os << rng;
  return os.str();
}
}  // namespace

std::uint64_t episode_seed(std::uint64_t seed, std::int64_t index) {
  return mix_seed(seed, static_cast<std::uint64_t>(index)) >> 1;  // 63 bits: fits signed seeds too
}

DqnTrainer::DqnTrainer(Env& env, const DqnParams& p, const TrainOptions& o)
    : env_(env),
      params_(p),
      opts_(o),
      learner_(env.observation_size(), env.action_count(), p, mix_seed(o.seed, 0xA11CE)),
      buffer_(static_cast<std::size_t>(p.buffer_size), env.observation_size()),
      rng_(mix_seed(o.seed, 0xB0B)),
      last_loss_(kNaN),
      obs_(env.observation_size()),
      next_obs_(env.observation_size()) {
  if (o.total_timesteps < 1) throw InputError("DQN training: --steps must be >= 1");
  if (o.checkpoint_every < 1) throw InputError("DQN training: checkpoint interval must be >= 1");
  state_.total_timesteps = o.total_timesteps;
  state_.seed = o.seed;
  state_.env = o.env;
}

void DqnTrainer::resume(const std::filesystem::path& checkpoint) {
  // every check before anything changes: a refused checkpoint leaves the trainer as it was
  auto [loaded, s] = learner_.read_checkpoint(checkpoint);
  if (s.seed != opts_.seed)
    throw InputError(fmt::format("{}: the checkpoint was trained with --seed {}, not {}", checkpoint.string(), s.seed,
                                 opts_.seed));
  if (!s.env.empty() && s.env != opts_.env)
    throw InputError(fmt::format("{}: the checkpoint was trained on '{}', not on '{}'", checkpoint.string(), s.env,
                                 opts_.env));
  s.env = opts_.env;
  std::istringstream is(s.rng_state);
  auto rng = rng_;
  is >> rng;
  if (!is) throw InputError(checkpoint.string() + ": bad generator state");
  learner_ = std::move(loaded);
  rng_ = rng;
  s.total_timesteps = opts_.total_timesteps;  // the command line may extend the run
  state_ = s;
  epsilon_ = exploration_rate(state_.num_timesteps, state_.total_timesteps, params_);
  need_reset_ = true;
}

void DqnTrainer::save_checkpoint(const std::filesystem::path& path) const {
  TrainerState s = state_;
  s.rng_state = rng_to_string(rng_);
  learner_.save_checkpoint(path, s);
}

void DqnTrainer::learn(const std::function<void(const TrainProgress&)>& on_progress,
                       std::optional<std::int64_t> max_steps) {
  const auto start = std::chrono::steady_clock::now();
  const std::int64_t first = state_.num_timesteps;
  std::int64_t end = state_.total_timesteps;
  if (max_steps) end = std::min(end, first + *max_steps);
  const int n_actions = env_.action_count();

  auto report = [&] {
    if (!on_progress) return;
    TrainProgress pr;
    pr.step = state_.num_timesteps;
    pr.total = state_.total_timesteps;
    pr.episodes = state_.episodes;
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    pr.steps_per_second = secs > 0 ? static_cast<double>(state_.num_timesteps - first) / secs : 0.0;
    pr.mean_episode_reward =
        state_.recent_rewards.empty()
            ? kNaN
            : std::accumulate(state_.recent_rewards.begin(), state_.recent_rewards.end(), 0.0) /
                  static_cast<double>(state_.recent_rewards.size());
    pr.epsilon = epsilon_;
    pr.last_loss = last_loss_;
    on_progress(pr);
  };

  while (state_.num_timesteps < end) {
    if (need_reset_) {
      env_.reset(episode_seed(state_.seed, state_.episodes), obs_);
      episode_return_ = 0.0;
      need_reset_ = false;
    }
    int action;
    if (state_.num_timesteps < params_.learning_starts) {
      action = static_cast<int>(uniform_index(rng_, static_cast<std::uint64_t>(n_actions)));
    } else if (uniform01(rng_) < epsilon_) {
      action = static_cast<int>(uniform_index(rng_, static_cast<std::uint64_t>(n_actions)));
    } else {
      action = learner_.greedy_action(obs_);
    }
    const EnvStep st = env_.step(action, next_obs_);
    ++state_.num_timesteps;
    episode_return_ += st.reward;
    buffer_.add(obs_, action, static_cast<float>(st.reward), next_obs_, st.terminated);
    obs_.swap(next_obs_);

    // SB3 _on_step: target update on the call counter, then the new exploration rate.
    if (state_.num_timesteps % params_.target_update_interval == 0) {
      learner_.update_target();
      ++state_.target_updates;
    }
    epsilon_ = exploration_rate(state_.num_timesteps, state_.total_timesteps, params_);

    if (st.terminated || st.truncated) {
      ++state_.episodes;
      state_.recent_rewards.push_back(episode_return_);
      if (state_.recent_rewards.size() > kRewardWindow) state_.recent_rewards.erase(state_.recent_rewards.begin());
      need_reset_ = true;
    }

    if (state_.num_timesteps % params_.train_freq == 0 && state_.num_timesteps > params_.learning_starts &&
        buffer_.size() > static_cast<std::size_t>(params_.learning_starts)) {
      for (int g = 0; g < params_.gradient_steps; ++g) {
        buffer_.sample(static_cast<std::size_t>(params_.batch_size), rng_, batch_);
        last_loss_ = learner_.train_step(batch_);
        ++state_.n_updates;
      }
    }

    if (!opts_.checkpoint_path.empty() && state_.num_timesteps % opts_.checkpoint_every == 0)
      save_checkpoint(opts_.checkpoint_path);
    if (opts_.progress_every > 0 && state_.num_timesteps % opts_.progress_every == 0) report();
  }
  if (opts_.progress_every <= 0 || state_.num_timesteps % opts_.progress_every != 0) report();  // final state
}

namespace {
// One episode of `policy` (observation -> action index), up to max_steps decisions.
template <typename Policy>
EpisodeResult run_episode(Env& env, std::uint64_t seed, int max_steps, Policy&& policy) {
  std::vector<float> obs(env.observation_size());
  env.reset(seed, obs);
  EpisodeResult r;
  for (; r.steps < max_steps;) {
    const EnvStep st = env.step(policy(obs), obs);
    ++r.steps;
    r.total_reward += st.reward;
    if (st.terminated || st.truncated) {
      r.terminated = st.terminated;
      break;
    }
  }
  return r;
}
}  // namespace

EpisodeResult run_greedy_episode(const QLearner& q, Env& env, std::uint64_t seed, int max_steps) {
  return run_episode(env, seed, max_steps, [&q](const std::vector<float>& obs) { return q.greedy_action(obs); });
}

EpisodeResult run_random_episode(Env& env, std::uint64_t seed, Rng& rng, int max_steps) {
  const auto actions = static_cast<std::uint64_t>(env.action_count());
  return run_episode(env, seed, max_steps,
                     [&rng, actions](const std::vector<float>&) { return static_cast<int>(uniform_index(rng, actions)); });
}

}  // namespace lgl::agents::dqn
