#include <gtest/gtest.h>

#include <iterator>

#include <fstream>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <set>
#include <vector>

#include "lgl/agents/dqn/params.hpp"
#include "small_params.hpp"
#include "lgl/agents/dqn/q_learner.hpp"
#include "lgl/agents/dqn/replay_buffer.hpp"
#include "lgl/agents/dqn/trainer.hpp"
#include "lgl/util/error.hpp"

using namespace lgl::agents::dqn;
namespace fs = std::filesystem;

namespace {

// Contextual bandit in episodes of 10 steps: the observation one-hot encodes a target in 0..4,
// the reward is 1 for choosing the target and 0 otherwise; the next target is (target*3 + action) % 5.
class MatchEnv : public Env {
 public:
  std::size_t observation_size() const override { return 5; }
  int action_count() const override { return 5; }
  void reset(std::uint64_t seed, std::span<float> obs) override {
    target_ = static_cast<int>(seed % 5);
    t_ = 0;
    write(obs);
  }
  EnvStep step(int action, std::span<float> obs) override {
    EnvStep s;
    s.reward = action == target_ ? 1.0 : 0.0;
    target_ = (target_ * 3 + action) % 5;
    s.truncated = ++t_ >= 10;
    write(obs);
    ++steps;
    return s;
  }
  int steps = 0;

 private:
  void write(std::span<float> obs) {
    std::fill(obs.begin(), obs.end(), 0.0f);
    obs[static_cast<std::size_t>(target_)] = 1.0f;
  }
  int target_ = 0, t_ = 0;
};

ReplayBatch fixed_batch(std::size_t n, std::size_t dim) {
  ReplayBatch b;
  b.size = n;
  b.obs_dim = dim;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t f = 0; f < dim; ++f) {
      b.obs.push_back(static_cast<float>(std::sin(0.7 * i + 1.3 * f)));
      b.next_obs.push_back(static_cast<float>(std::cos(0.5 * i + 0.9 * f)));
    }
    b.actions.push_back(static_cast<std::int64_t>(i % 5));
    b.rewards.push_back(static_cast<float>(i % 3) * 0.5f);
    b.dones.push_back(i % 4 == 0 ? 1.0f : 0.0f);
  }
  return b;
}

using test::small_params;

fs::path temp_file(const char* name) { return fs::temp_directory_path() / (std::string("lgl_dqn_test_") + name); }

}  // namespace

// Whether a temporary of `path` is left in its folder: write_file_atomically's are "<name>.tmp.<pid>.<hex>" (review
// 30: the tests looked for "<name>.tmp", a name never used, so they could not fail).
bool has_temporaries(const fs::path& path) {
  const std::string prefix = path.filename().string() + ".tmp";
  for (const auto& e : fs::directory_iterator(path.parent_path()))
    if (e.path().filename().string().rfind(prefix, 0) == 0) return true;
  return false;
}

TEST(ReplayBuffer, WrapsAroundOverwritingTheOldest) {
  ReplayBuffer buf(3, 2);
  for (int i = 0; i < 5; ++i) {
    const std::vector<float> o{float(i), float(-i)};
    buf.add(o, i, 10.0f * i, o, false);
  }
  EXPECT_TRUE(buf.full());
  EXPECT_EQ(buf.size(), 3u);
  EXPECT_EQ(buf.next_slot(), 2u);
  // Slots after 5 adds into capacity 3: slot 0 <- #3, slot 1 <- #4, slot 2 <- #2.
  EXPECT_EQ(buf.action_at(0), 3);
  EXPECT_EQ(buf.action_at(1), 4);
  EXPECT_EQ(buf.action_at(2), 2);
  EXPECT_EQ(buf.obs_at(1)[1], -4.0f);
  EXPECT_EQ(buf.reward_at(2), 20.0f);
}

TEST(ReplayBuffer, SamplesOnlyFilledSlotsAndCoversThem) {
  ReplayBuffer buf(100, 1);
  for (int i = 0; i < 5; ++i) {
    const std::vector<float> o{float(i)};
    buf.add(o, i, 0.0f, o, i == 4);
  }
  Rng rng(42);
  ReplayBatch b;
  buf.sample(1000, rng, b);
  std::set<std::size_t> seen(b.slots.begin(), b.slots.end());
  EXPECT_EQ(seen, (std::set<std::size_t>{0, 1, 2, 3, 4}));
  for (std::size_t k = 0; k < b.size; ++k) {
    EXPECT_EQ(b.obs[k], static_cast<float>(b.slots[k]));  // rows copy their slot
    EXPECT_EQ(b.actions[k], static_cast<std::int64_t>(b.slots[k]));
    EXPECT_EQ(b.dones[k], b.slots[k] == 4 ? 1.0f : 0.0f);
  }
}

TEST(ReplayBuffer, SamplingIsDeterministicPerSeed) {
  ReplayBuffer buf(50, 1);
  for (int i = 0; i < 50; ++i) {
    const std::vector<float> o{float(i)};
    buf.add(o, 0, 0.0f, o, false);
  }
  Rng a(7), b(7), c(8);
  ReplayBatch ba, bb, bc;
  buf.sample(64, a, ba);
  buf.sample(64, b, bb);
  buf.sample(64, c, bc);
  EXPECT_EQ(ba.slots, bb.slots);
  EXPECT_NE(ba.slots, bc.slots);
}

TEST(ReplayBuffer, EmptyOrWrongSizeIsAnError) {
  ReplayBuffer buf(4, 2);
  Rng rng(1);
  ReplayBatch b;
  EXPECT_THROW(buf.sample(1, rng, b), lgl::InputError);
  const std::vector<float> bad{1.0f};
  EXPECT_THROW(buf.add(bad, 0, 0.0f, bad, false), lgl::InputError);
}

// get_linear_fn(1.0, 0.05, 0.7) at progress = step / 200000: 1 - 0.95 progress / 0.7 up to 0.7, then 0.05.
TEST(Exploration, LinearScheduleValues) {
  const DqnParams p;
  EXPECT_DOUBLE_EQ(exploration_rate(0, 200000, p), 1.0);
  EXPECT_NEAR(exploration_rate(70000, 200000, p), 0.525, 1e-12);
  EXPECT_NEAR(exploration_rate(28000, 200000, p), 0.81, 1e-12);
  EXPECT_NEAR(exploration_rate(140000, 200000, p), 0.05, 1e-12);
  EXPECT_DOUBLE_EQ(exploration_rate(140001, 200000, p), 0.05);
  EXPECT_DOUBLE_EQ(exploration_rate(200000, 200000, p), 0.05);
}

TEST(Params, ValidationNamesTheField) {
  DqnParams p;
  p.gamma = 1.5;
  try {
    validate(p);
    FAIL() << "expected InputError";
  } catch (const lgl::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("gamma"), std::string::npos);
  }
  EXPECT_NO_THROW(validate(DqnParams{}));
}

TEST(QLearner, OneGradientStepReducesTdLossOnAFixedBatch) {
  QLearner q(25, 5, DqnParams{}, 3);
  const ReplayBatch b = fixed_batch(32, 25);
  const double before = q.td_loss(b);
  const double reported = q.train_step(b);
  const double after = q.td_loss(b);
  EXPECT_DOUBLE_EQ(reported, before);
  EXPECT_LT(after, before);
}

// The loss against a hand-written SB3 formula: y = r + (1 - done) gamma max Q_target(s'),
// loss = mean smooth_l1(Q(s, a) - y), evaluated from the networks' own outputs.
TEST(QLearner, TdLossMatchesHuberByHand) {
  DqnParams p;
  p.net_arch = {4};
  QLearner q(2, 2, p, 1);
  ReplayBatch b;
  b.size = 2;
  b.obs_dim = 2;
  b.obs = {0.1f, 0.2f, -0.3f, 0.4f};
  b.next_obs = {0.5f, -0.6f, 0.7f, 0.8f};
  b.actions = {1, 0};
  b.rewards = {3.0f, -0.2f};
  b.dones = {0.0f, 1.0f};
  const auto q0 = q.q_values(std::span<const float>(b.obs.data(), 2));
  const auto q1 = q.q_values(std::span<const float>(b.obs.data() + 2, 2));
  const auto t0 = q.target_q_values(std::span<const float>(b.next_obs.data(), 2));
  const double y0 = 3.0 + 0.8 * std::max(t0[0], t0[1]);
  const double y1 = -0.2;  // done: no bootstrap
  auto huber = [](double d) { return std::abs(d) < 1.0 ? 0.5 * d * d : std::abs(d) - 0.5; };
  const double want = 0.5 * (huber(q0[1] - y0) + huber(q1[0] - y1));
  EXPECT_NEAR(q.td_loss(b), want, 1e-5);
}

TEST(QLearner, SaveLoadRoundTripGivesIdenticalActions) {
  QLearner q(25, 5, DqnParams{}, 11);
  const ReplayBatch b = fixed_batch(32, 25);
  for (int i = 0; i < 20; ++i) q.train_step(b);  // move away from the initial weights
  const fs::path path = temp_file("model.pt");
  q.save_model(path);
  const QLearner r = QLearner::load_model(path);
  EXPECT_FALSE(has_temporaries(path));
  for (std::size_t i = 0; i < 32; ++i) {
    const std::span<const float> o(b.obs.data() + i * 25, 25);
    EXPECT_EQ(q.greedy_action(o), r.greedy_action(o));
    EXPECT_EQ(q.q_values(o), r.q_values(o));  // bit-identical
  }
  // Bytes flipped inside a weight tensor (the 256 x 256 layer is most of the file): libtorch reads it without a
  // complaint, the checksum does not match (review 30: such a model drove and crashed in every episode).
  std::string bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  ASSERT_GT(bytes.size(), 200000u);
  for (std::size_t i = 0; i < 64; ++i) bytes[bytes.size() * 6 / 10 + i] ^= 0x5a;
  const fs::path damaged = temp_file("damaged.pt");
  std::ofstream(damaged, std::ios::binary) << bytes;
  try {
    (void)QLearner::load_model(damaged);
    ADD_FAILURE() << "a damaged model loaded";
  } catch (const lgl::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("damaged"), std::string::npos) << e.what();
  }
  fs::remove(damaged);
  fs::remove(path);
  EXPECT_THROW(QLearner::load_model(path), lgl::InputError);
}

TEST(QLearner, SameSeedSameWeights) {
  const std::vector<float> o(25, 0.3f);
  EXPECT_EQ(QLearner(25, 5, DqnParams{}, 5).q_values(o), QLearner(25, 5, DqnParams{}, 5).q_values(o));
  EXPECT_NE(QLearner(25, 5, DqnParams{}, 5).q_values(o), QLearner(25, 5, DqnParams{}, 6).q_values(o));
}

TEST(DqnTrainer, TargetUpdatesEveryIntervalSteps) {
  MatchEnv env;
  const DqnParams p = small_params();  // interval 7, learning starts after 20
  TrainOptions o;
  o.total_timesteps = 1000;
  o.seed = 1;
  DqnTrainer t(env, p, o);
  const std::vector<float> probe{0, 0, 1, 0, 0};
  // SB3 order per step: store, target update (on multiples of 7), then the gradient step. So the
  // target taken at step 49 holds the online weights as they were after step 48's gradient step.
  t.learn({}, 48);
  EXPECT_EQ(t.state().target_updates, 6);
  const auto online48 = t.learner().q_values(probe);
  t.learn({}, 1);  // 49 = 7 * 7
  EXPECT_EQ(t.state().target_updates, 7);
  EXPECT_EQ(t.learner().target_q_values(probe), online48);
  EXPECT_NE(t.learner().q_values(probe), online48);  // the online net moved on
  t.learn({}, 6);  // 55: no update in between, the target is frozen
  EXPECT_EQ(t.state().target_updates, 7);
  EXPECT_EQ(t.learner().target_q_values(probe), online48);
  const auto online55 = t.learner().q_values(probe);
  t.learn({}, 1);  // 56 = 8 * 7
  EXPECT_EQ(t.state().target_updates, 8);
  EXPECT_EQ(t.learner().target_q_values(probe), online55);
  EXPECT_EQ(t.state().n_updates, 56 - 20);  // train_freq 1 once num_timesteps > learning_starts
}

TEST(DqnTrainer, SameSeedSameRun) {
  auto run = [](std::uint64_t seed) {
    MatchEnv env;
    TrainOptions o;
    o.total_timesteps = 300;
    o.seed = seed;
    DqnTrainer t(env, small_params(), o);
    t.learn();
    return t.learner().q_values(std::vector<float>{1, 0, 0, 0, 0});
  };
  EXPECT_EQ(run(4), run(4));
  EXPECT_NE(run(4), run(5));
}

TEST(DqnTrainer, CheckpointResumeRestoresCountersNetsAndOptimizer) {
  MatchEnv env;
  TrainOptions o;
  o.total_timesteps = 400;
  o.seed = 9;
  const fs::path ckpt = temp_file("ckpt.pt");
  DqnTrainer a(env, small_params(), o);
  a.learn({}, 150);
  a.save_checkpoint(ckpt);

  MatchEnv env2;
  DqnTrainer b(env2, small_params(), o);
  b.resume(ckpt);
  EXPECT_EQ(b.state().num_timesteps, 150);
  EXPECT_EQ(b.state().n_updates, a.state().n_updates);
  EXPECT_EQ(b.state().target_updates, a.state().target_updates);
  EXPECT_EQ(b.state().episodes, a.state().episodes);
  EXPECT_EQ(b.state().recent_rewards, a.state().recent_rewards);
  EXPECT_DOUBLE_EQ(b.epsilon(), a.epsilon());
  const std::vector<float> probe{0, 1, 0, 0, 0};
  EXPECT_EQ(a.learner().q_values(probe), b.learner().q_values(probe));
  EXPECT_EQ(a.learner().target_q_values(probe), b.learner().target_q_values(probe));
  // Adam's moments came back too: the same gradient step gives the same weights.
  const ReplayBatch batch = fixed_batch(32, 5);
  a.learner().train_step(batch);
  b.learner().train_step(batch);
  EXPECT_EQ(a.learner().q_values(probe), b.learner().q_values(probe));
  // Resumed training runs to the total.
  b.learn();
  EXPECT_EQ(b.state().num_timesteps, 400);
  fs::remove(ckpt);
}

// Review 31: a checkpoint refused after its networks were read (here: another seed) had already replaced the
// trainer's weights; a caller that caught the error went on with them. Now nothing changes.
TEST(DqnTrainer, ARefusedCheckpointLeavesTheTrainerAsItWas) {
  MatchEnv env;
  TrainOptions o;
  o.total_timesteps = 400;
  o.seed = 9;
  const fs::path ckpt = temp_file("refused.pt");
  DqnTrainer a(env, small_params(), o);
  a.learn({}, 150);
  a.save_checkpoint(ckpt);

  MatchEnv env2;
  TrainOptions other = o;
  other.seed = 10;
  DqnTrainer b(env2, small_params(), other);
  b.learn({}, 60);
  const std::vector<float> probe{0, 1, 0, 0, 0};
  const auto q_before = b.learner().q_values(probe), target_before = b.learner().target_q_values(probe);
  ASSERT_NE(q_before, a.learner().q_values(probe));
  try {
    b.resume(ckpt);
    ADD_FAILURE() << "a checkpoint of another seed was accepted";
  } catch (const lgl::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--seed 9"), std::string::npos) << e.what();
  }
  EXPECT_EQ(b.learner().q_values(probe), q_before);
  EXPECT_EQ(b.learner().target_q_values(probe), target_before);
  EXPECT_EQ(b.state().num_timesteps, 60);
  // and it trains on as if nothing had happened: like a twin that never saw the file
  MatchEnv env3;
  DqnTrainer c(env3, small_params(), other);
  c.learn({}, 60);
  try {
    c.resume(ckpt);
  } catch (const lgl::InputError&) {
  }
  c.learn({}, 40);
  MatchEnv env4;
  DqnTrainer d(env4, small_params(), other);
  d.learn({}, 60);
  d.learn({}, 40);
  EXPECT_EQ(c.learner().q_values(probe), d.learner().q_values(probe));
  fs::remove(ckpt);
}

TEST(DqnTrainer, PeriodicCheckpointsAreWrittenAtomically) {
  MatchEnv env;
  TrainOptions o;
  o.total_timesteps = 120;
  o.seed = 2;
  o.checkpoint_path = temp_file("periodic.pt");
  o.checkpoint_every = 50;
  fs::remove(o.checkpoint_path);
  DqnTrainer t(env, small_params(), o);
  t.learn({}, 60);
  ASSERT_TRUE(fs::exists(o.checkpoint_path));
  EXPECT_FALSE(has_temporaries(o.checkpoint_path));
  DqnTrainer r(env, small_params(), o);
  r.resume(o.checkpoint_path);
  EXPECT_EQ(r.state().num_timesteps, 50);
  fs::remove(o.checkpoint_path);
}

// An env that ends episodes both ways: action 0 terminates (a "crash"), the 6th decision truncates (the time
// limit); it records the reset seeds, the actions and how each step ended. Its observation is the step index and
// the episode's seed, so a stored transition can be matched to the step that made it.
class EndsBothWaysEnv : public Env {
 public:
  std::size_t observation_size() const override { return 2; }
  int action_count() const override { return 5; }
  void reset(std::uint64_t seed, std::span<float> obs) override {
    seeds.push_back(seed);
    t_ = 0;
    write(obs);
  }
  EnvStep step(int action, std::span<float> obs) override {
    EnvStep s;
    actions.push_back(action);
    ++t_;
    s.terminated = action == 0;
    s.truncated = !s.terminated && t_ >= 6;
    s.reward = s.terminated ? -1.0 : 0.1;
    ends.push_back(s.terminated ? 'T' : (s.truncated ? 't' : '-'));
    write(obs);
    return s;
  }
  std::vector<std::uint64_t> seeds;
  std::vector<int> actions;
  std::vector<char> ends;

 private:
  void write(std::span<float> obs) {
    obs[0] = static_cast<float>(t_);
    obs[1] = static_cast<float>(seeds.back() % 1000);
  }
  int t_ = 0;
};

// Review 30: storing time-limit ends as terminal, dropping the uniform warm-up, or resetting every episode with one
// seed passed every test. SB3 stores done = terminated only (a time limit is bootstrapped), acts uniformly at
// random before learning_starts whatever epsilon is, and each episode gets its own seed.
TEST(DqnTrainer, StoresOnlyCrashesAsTerminalWarmsUpUniformlyAndSeedsEachEpisode) {
  EndsBothWaysEnv env;
  DqnParams p = small_params();
  p.learning_starts = 200;
  p.buffer_size = 1000;
  p.exploration_initial_eps = 0.0;  // greedy from the start: only the warm-up may act at random
  p.exploration_final_eps = 0.0;
  TrainOptions o;
  o.total_timesteps = 400;
  o.seed = 4;
  DqnTrainer t(env, p, o);
  t.learn();
  ASSERT_EQ(env.ends.size(), 400u);
  const ReplayBuffer& b = t.buffer();
  ASSERT_EQ(b.size(), 400u);
  int terminated = 0, truncated = 0;
  for (std::size_t i = 0; i < 400; ++i) {
    EXPECT_EQ(b.done_at(i), env.ends[i] == 'T' ? 1.0f : 0.0f) << "slot " << i << " ended '" << env.ends[i] << "'";
    EXPECT_EQ(b.action_at(i), env.actions[i]);
    terminated += env.ends[i] == 'T';
    truncated += env.ends[i] == 't';
  }
  EXPECT_GT(terminated, 10);
  EXPECT_GT(truncated, 3);
  // The warm-up: every action about equally often (200 draws, 40 expected each), not the greedy one alone.
  std::vector<int> count(5, 0);
  for (int i = 0; i < 200; ++i) ++count[static_cast<std::size_t>(env.actions[static_cast<std::size_t>(i)])];
  for (int k = 0; k < 5; ++k) EXPECT_GT(count[static_cast<std::size_t>(k)], 20) << "action " << k;
  // Every episode its own seed.
  std::vector<std::uint64_t> seeds = env.seeds;
  std::sort(seeds.begin(), seeds.end());
  EXPECT_EQ(std::unique(seeds.begin(), seeds.end()) - seeds.begin(), static_cast<long>(env.seeds.size()));
  EXPECT_GT(env.seeds.size(), 20u);
}

// The whole pipeline learns something: on the matching game, greedy play after 3000 steps beats
// the uniform-random policy (expected return 2 of 10) by a wide margin.
TEST(DqnTrainer, LearnsTheMatchingGame) {
  MatchEnv env;
  DqnParams p = small_params();
  p.net_arch = {64, 64};
  p.learning_starts = 100;
  p.target_update_interval = 50;
  p.exploration_fraction = 0.5;
  TrainOptions o;
  o.total_timesteps = 3000;
  o.seed = 3;
  DqnTrainer t(env, p, o);
  t.learn();
  double greedy = 0.0, random = 0.0;
  Rng rng(1);
  for (int s = 0; s < 10; ++s) {
    greedy += run_greedy_episode(t.learner(), env, static_cast<std::uint64_t>(s)).total_reward;
    random += run_random_episode(env, static_cast<std::uint64_t>(s), rng).total_reward;
  }
  EXPECT_GT(greedy / 10.0, 8.0);
  EXPECT_LT(random / 10.0, 4.0);
}
