#include <gtest/gtest.h>

#include <fstream>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "lgl/agents/dqn/dqn_agent.hpp"
#include "lgl/agents/dqn/highway_env.hpp"
#include "lgl/agents/episode.hpp"
#include "lgl/agents/dqn/rng.hpp"
#include "lgl/agents/dqn/trainer.hpp"
#include "lgl/util/command.hpp"
#include "lgl/util/error.hpp"
#include "small_params.hpp"

using namespace lgl::agents::dqn;

// Two independent implementations of highway-v0's reward must agree: ours (lgl::agents::
// highway_reward on the Observation) and the simulator's own Simulator::reward().
TEST(HighwayDqnEnv, RewardAgreesWithTheSimulatorsOwnAndEpisodesEndLikeHighwayV0) {
  HighwayDqnEnv env(lgl::sim::SimConfig{});
  std::vector<float> obs(env.observation_size());
  ASSERT_EQ(obs.size(), 25u);
  Rng rng(5);
  int steps = 0, crashes = 0;
  for (std::uint64_t seed = 0; seed < 6; ++seed) {
    env.reset(seed, obs);
    EXPECT_EQ(obs[0], 1.0f);                          // ego presence
    EXPECT_NEAR(obs[3], 25.0 / 80.0, 1e-6);           // ego starts at 25 m/s, heading 0
    for (int t = 0; t < 100; ++t) {
      const int a = static_cast<int>(uniform_index(rng, 5));
      const EnvStep s = env.step(a, obs);
      ++steps;
      EXPECT_NEAR(s.reward, env.simulator().reward(), 1e-9) << "seed " << seed << " step " << t;
      EXPECT_EQ(s.terminated, env.simulator().crashed());
      if (s.terminated || s.truncated) {
        crashes += s.terminated;
        EXPECT_LE(t + 1, 40);  // 40 decisions of 1 s at most
        break;
      }
    }
  }
  EXPECT_GT(steps, 6);
  EXPECT_GT(crashes, 0);  // random driving in density-1 traffic crashes sometimes
  EXPECT_THROW(env.step(5, obs), lgl::InputError);
}

TEST(HighwayDqnEnv, SameSeedSameObservations) {
  HighwayDqnEnv a(lgl::sim::SimConfig{}), b(lgl::sim::SimConfig{});
  std::vector<float> oa(25), ob(25);
  a.reset(17, oa);
  b.reset(17, ob);
  EXPECT_EQ(oa, ob);
  for (int t = 0; t < 10; ++t) {
    a.step(t % 5, oa);
    b.step(t % 5, ob);
    EXPECT_EQ(oa, ob);
  }
}

// Review 30 (T4): the same seed trains the same network on the highway environment too (DqnTrainer's own
// same-seed test uses a toy environment): traffic, exploration, replay sampling and initial weights all come
// from the seed.
TEST(DqnTrainer, SameSeedSameNetworkOnTheHighway) {
  lgl::sim::SimConfig c;
  c.duration = 8.0;  // several episodes within the run
  auto train = [&](std::uint64_t seed) {
    HighwayDqnEnv env(c);
    const DqnParams p = test::small_params();
    TrainOptions o;
    o.total_timesteps = 120;
    o.seed = seed;
    DqnTrainer t(env, p, o);
    t.learn();
    EXPECT_GT(t.state().episodes, 2);
    EXPECT_GT(t.state().n_updates, 50);
    std::vector<float> obs(env.observation_size());
    env.reset(99, obs);
    return t.learner().q_values(obs);
  };
  const std::vector<float> a = train(3);
  EXPECT_EQ(a, train(3));  // bit for bit
  EXPECT_NE(a, train(4));
}

// The DqnAgent (lgl::agents::Agent, for the shared episode runner) drives exactly like the training
// environment's greedy loop: same seed -> same simulator metrics.
TEST(DqnAgent, SameEpisodeAsTheEnvGreedyLoop) {
  auto q = std::make_shared<QLearner>(25, 5, DqnParams{}, 21);
  lgl::sim::SimConfig c;
  c.density = 0.7;
  HighwayDqnEnv env(c);
  const EpisodeResult mine = run_greedy_episode(*q, env, 8);
  const lgl::sim::EpisodeMetrics want = env.simulator().metrics();
  lgl::sim::Simulator sim(c);
  DqnAgent agent(q);
  const lgl::agents::EpisodeResult r = lgl::agents::run_episode(sim, agent, 8);
  EXPECT_EQ(r.metrics.frames, want.frames);
  EXPECT_EQ(r.metrics.crashed, want.crashed);
  EXPECT_EQ(r.metrics.mean_speed, want.mean_speed);
  EXPECT_EQ(r.metrics.lane_changes, want.lane_changes);
  EXPECT_EQ(agent.counters().cycles, mine.steps);
}

#ifdef LGL_DQN_CLI
namespace {
int run_cli(const std::string& args, std::string* out = nullptr) {
  const lgl::CommandResult c = lgl::run_command(std::string(LGL_DQN_CLI) + " " + args + " 2>&1");
  if (out != nullptr) *out = c.out;
  return c.status;
}
}  // namespace

TEST(LglDqnCli, TrainThenRunPrintsMetricsAndBadInputExitsTwo) {
  const auto dir = std::filesystem::temp_directory_path() / "lgl_dqn_cli_test";
  std::filesystem::remove_all(dir);
  const std::string model = (dir / "m.pt").string();
  std::string out;
  ASSERT_EQ(run_cli("train-dqn --steps 300 --seed 1 --quiet --checkpoint-every 100 --out " + model, &out), 0) << out;
  EXPECT_TRUE(std::filesystem::exists(model));
  EXPECT_TRUE(std::filesystem::exists(model + ".ckpt"));
  EXPECT_NE(out.find("trained 300 steps"), std::string::npos) << out;
  ASSERT_EQ(run_cli("run --agent dqn --model " + model + " --episodes 2 --seed 3 --density 0.5", &out), 0) << out;
  EXPECT_NE(out.find("summary agent=dqn env=paper episodes=2 density=0.5 success_rate="), std::string::npos) << out;
  // One episode adds `lgl run`'s summary, which quotes the paper's Table I row only in the paper's setting
  // (it did on highway-v0 too, and with the duration or traffic changed).
  ASSERT_EQ(run_cli("run --agent dqn --model " + model + " --episodes 1 --seed 3 --density 0.5", &out), 0) << out;
  EXPECT_NE(out.find("(paper RL, low density: 29.14)"), std::string::npos) << out;
  for (const char* other : {"--env highway-v0", "--duration 20", "--traffic idm"}) {
    ASSERT_EQ(run_cli("run --agent dqn --model " + model + " --episodes 1 --seed 3 --density 0.5 " + other, &out), 0)
        << other << ": " << out;
    EXPECT_NE(out.find("mean speed"), std::string::npos) << other << ": " << out;
    EXPECT_EQ(out.find("(paper"), std::string::npos) << other << ": " << out;
  }
  // Resume to a larger total from the checkpoint.
  ASSERT_EQ(run_cli("train-dqn --steps 400 --seed 1 --quiet --out " + model + " --resume " + model + ".ckpt", &out), 0) << out;
  EXPECT_NE(out.find("trained 400 steps (100 this run)"), std::string::npos) << out;
  // Another seed or environment than the checkpoint's is refused (review 30: it was taken silently).
  EXPECT_EQ(run_cli("train-dqn --steps 500 --seed 2 --quiet --out " + model + " --resume " + model + ".ckpt", &out), 2) << out;
  EXPECT_NE(out.find("trained with --seed 1, not 2"), std::string::npos) << out;
  EXPECT_EQ(run_cli("train-dqn --steps 500 --seed 1 --density 0.5 --quiet --out " + model + " --resume " + model + ".ckpt", &out), 2)
      << out;
  EXPECT_NE(out.find("the checkpoint was trained on 'lanes 4, vehicles 50, density 1,"), std::string::npos) << out;
  EXPECT_EQ(run_cli("run --agent dqn --model " + (dir / "missing.pt").string(), &out), 2) << out;
  EXPECT_NE(out.find("missing.pt"), std::string::npos) << out;
  EXPECT_EQ(run_cli("run --agent dqn --model " + model + " --density -1", &out), 2) << out;
  EXPECT_EQ(run_cli("run --agent lattice", &out), 2) << out;
  // Review 30: a --config file's density was replaced by --density's default 1.0, and --env beside --config
  // was accepted and ignored.
  const std::string cfg = (dir / "d05.yaml").string();
  std::ofstream(cfg) << "density: 0.5\nduration: 10\n";
  ASSERT_EQ(run_cli("run --agent dqn --model " + model + " --episodes 2 --seed 3 --quiet --config " + cfg, &out), 0) << out;
  EXPECT_NE(out.find("episodes=2 density=0.5 "), std::string::npos) << out;
  ASSERT_EQ(run_cli("run --agent dqn --model " + model + " --episodes 2 --seed 3 --quiet --config " + cfg + " --density 0.7", &out), 0) << out;
  EXPECT_NE(out.find("episodes=2 density=0.7 "), std::string::npos) << out;
  EXPECT_EQ(run_cli("run --agent dqn --model " + model + " --episodes 2 --config " + cfg + " --env paper", &out), 2) << out;
  EXPECT_NE(out.find("--env: not with --config"), std::string::npos) << out;
  // Review 31: a checkpoint trained on a config file is resumed only on that file: another IDM constant, which the
  // settings above do not name, is another environment.
  const std::string cfg_model = (dir / "cfg.pt").string();
  ASSERT_EQ(run_cli("train-dqn --steps 120 --seed 1 --quiet --checkpoint-every 60 --config " + cfg + " --out " + cfg_model, &out), 0)
      << out;
  ASSERT_EQ(run_cli("train-dqn --steps 140 --seed 1 --quiet --config " + cfg + " --out " + cfg_model + " --resume " + cfg_model +
                        ".ckpt", &out), 0) << out;
  // What the file says counts, not how (review 33, N2): another comment and layout resume.
  std::ofstream(cfg) << "# the same environment\nduration: 10   # [s]\ndensity: 0.5\n";
  ASSERT_EQ(run_cli("train-dqn --steps 160 --seed 1 --quiet --config " + cfg + " --out " + cfg_model + " --resume " + cfg_model +
                        ".ckpt", &out), 0) << out;
  std::ofstream(cfg) << "density: 0.5\nduration: 10\nidm:\n  comfort_acc_max: 2.5  # [m/s^2]\n";
  EXPECT_EQ(run_cli("train-dqn --steps 180 --seed 1 --quiet --config " + cfg + " --out " + cfg_model + " --resume " + cfg_model +
                        ".ckpt", &out), 2) << out;
  EXPECT_NE(out.find("config file fnv1a"), std::string::npos) << out;
  // A refused training leaves no folder behind (it created those of --out and --checkpoint first).
  for (const std::string& flags : std::vector<std::string>{"--steps 0", "--density -1", "--env foo",
                                                           "--resume " + (dir / "missing.ckpt").string()}) {
    EXPECT_EQ(run_cli("train-dqn --quiet " + flags + " --out " + (dir / "new" / "m.pt").string() + " --checkpoint " +
                          (dir / "ck" / "c.pt").string(), &out), 2) << flags << ": " << out;
    EXPECT_FALSE(std::filesystem::exists(dir / "new")) << flags;
    EXPECT_FALSE(std::filesystem::exists(dir / "ck")) << flags;
  }
  std::filesystem::remove_all(dir);
}

#endif
