// Throughput of the DQN baseline's parts: env decision step (15 simulator frames + observation +
// reward), greedy action, one gradient step (batch 32), and whole training steps.
#include <benchmark/benchmark.h>

#include <vector>

#include "lgl/agents/dqn/highway_env.hpp"
#include "lgl/agents/dqn/q_learner.hpp"
#include "lgl/agents/dqn/replay_buffer.hpp"
#include "lgl/agents/dqn/trainer.hpp"

using namespace lgl::agents::dqn;

static void BM_EnvStep(benchmark::State& state) {
  lgl::sim::SimConfig c;
  c.density = static_cast<double>(state.range(0)) / 10.0;
  HighwayDqnEnv env(c);
  std::vector<float> obs(env.observation_size());
  Rng rng(1);
  std::uint64_t seed = 0;
  env.reset(seed++, obs);
  for (auto _ : state) {
    const EnvStep s = env.step(static_cast<int>(uniform_index(rng, 5)), obs);
    if (s.terminated || s.truncated) env.reset(seed++, obs);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_EnvStep)->Arg(10)->Arg(5);

static void BM_GreedyAction(benchmark::State& state) {
  set_torch_threads(1);
  QLearner q(25, 5, DqnParams{}, 1);
  std::vector<float> obs(25, 0.1f);
  for (auto _ : state) benchmark::DoNotOptimize(q.greedy_action(obs));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_GreedyAction);

static void BM_GradientStep(benchmark::State& state) {
  set_torch_threads(1);
  QLearner q(25, 5, DqnParams{}, 1);
  ReplayBuffer buf(1000, 25);
  Rng rng(2);
  std::vector<float> o(25);
  for (int i = 0; i < 1000; ++i) {
    for (auto& x : o) x = static_cast<float>(uniform01(rng));
    buf.add(o, static_cast<int>(i % 5), 0.5f, o, i % 40 == 0);
  }
  ReplayBatch b;
  for (auto _ : state) {
    buf.sample(32, rng, b);
    benchmark::DoNotOptimize(q.train_step(b));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_GradientStep);

// Whole SB3-style training steps on highway-v0 (after learning_starts: act, step, store, train).
static void BM_TrainStep(benchmark::State& state) {
  set_torch_threads(1);
  HighwayDqnEnv env(lgl::sim::SimConfig{});
  TrainOptions o;
  o.total_timesteps = 1'000'000'000;
  DqnTrainer t(env, DqnParams{}, o);
  t.learn({}, 300);  // past learning_starts
  for (auto _ : state) t.learn({}, 100);
  state.SetItemsProcessed(state.iterations() * 100);
}
BENCHMARK(BM_TrainStep)->Unit(benchmark::kMillisecond);
