// lgl-dqn: the DQN baseline (libtorch), kept out of the main `lgl` program so that no other command
// pays libtorch's start-up. `lgl train-dqn ...` and `lgl run --agent dqn ...` exec this program with
// the same arguments. Exit codes: 0 success, 1 internal failure, 2 bad input.
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <limits>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <fmt/core.h>
#include <yaml-cpp/exceptions.h>

#include "../cli/decimal_option.hpp"
#include "lgl/agents/dqn/dqn_agent.hpp"
#include "lgl/agents/dqn/highway_env.hpp"
#include "lgl/agents/episode.hpp"
#include "lgl/agents/dqn/params.hpp"
#include "lgl/agents/dqn/q_learner.hpp"
#include "lgl/agents/dqn/trainer.hpp"
#include "lgl/experiment/experiment.hpp"
#include "lgl/sim/config.hpp"
#include "lgl/util/error.hpp"
#include "lgl/util/files.hpp"
#include "lgl/util/hash.hpp"
#include "lgl/util/yaml.hpp"

namespace fs = std::filesystem;
using namespace lgl::agents::dqn;

namespace {

struct EnvOptions {
  std::string env;          // "highway-v0" | "paper"
  bool env_given = false;   // --env was on the command line (an error beside --config)
  std::string config;       // optional SimConfig YAML (replaces the env's base config)
  std::optional<double> density;  // default: the config file's, else 1.0
  std::optional<double> duration;
  std::optional<std::string> traffic;
};

void add_env_options(CLI::App* cmd, EnvOptions& o, const std::string& default_env) {
  o.env = default_env;
  cmd->add_option("--env", o.env,
                  "highway-v0 (40 s, IDM, 1 Hz) | paper (the paper's experiment: 60 s, NDE traffic; DQN decides at 1 Hz)")
      ->capture_default_str()
      ->each([&o](const std::string&) { o.env_given = true; });
  cmd->add_option("--config", o.config,
                  "Simulator config YAML (instead of --env; --density, --duration and --traffic override its values; "
                  "the decision rate is 1 Hz)");
  cmd->add_option("--density", o.density, "Traffic density (HighwayEnv vehicles_density) [default: 1, or the --config file's]");
  cmd->add_option("--duration", o.duration, "Episode length [s] (default: the env's)");
  cmd->add_option("--traffic", o.traffic, "Traffic model idm | nde (default: the env's)");
}

lgl::sim::SimConfig make_config(const EnvOptions& o, std::uint64_t seed) {
  if (o.density && (!(*o.density > 0.0) || !std::isfinite(*o.density)))
    throw lgl::InputError("--density: must be a positive number");
  if (!o.config.empty() && o.env_given)
    throw lgl::InputError("--env: not with --config (the file replaces the env's base config)");
  const double density = o.density.value_or(1.0);
  lgl::sim::SimConfig c;
  if (!o.config.empty()) {
    c = lgl::sim::load_sim_config(o.config);
    if (o.density) c.density = *o.density;  // else the file's (it was replaced by 1.0: review 30)
  } else if (o.env == "paper") {
    c = lgl::agents::paper_sim_config(density, seed);
  } else if (o.env != "highway-v0") {
    throw lgl::InputError("--env: '" + o.env + "' is not highway-v0 or paper");
  } else {
    c.density = density;
  }
  c.policy_frequency = 1.0;  // the DQN's decision rate (DiscreteMetaAction at 1 Hz, as trained)
  if (o.duration) {
    if (!(*o.duration > 0.0)) throw lgl::InputError("--duration: must be > 0");
    c.duration = *o.duration;
  }
  if (o.traffic) c.traffic = lgl::sim::traffic_model_from_string(*o.traffic, "--traffic");
  return c;
}

// The paper's experiment as `lgl run` drives it: only then does the summary quote the paper's Table I row.
bool is_paper_setting(const EnvOptions& o) {
  return o.env == "paper" && o.config.empty() && !o.duration && !o.traffic;
}

std::string format_duration(double s) {
  if (!std::isfinite(s) || s < 0) return "--";
  const long t = static_cast<long>(s + 0.5);
  return fmt::format("{}m{:02}s", t / 60, t % 60);
}

// One progress line on stderr, redrawn with '\r' on a terminal, one line per 10 000 steps otherwise.
class ProgressBar {
 public:
  ProgressBar() : tty_(isatty(STDERR_FILENO) != 0) {}
  void operator()(const TrainProgress& p) {
    const double frac = static_cast<double>(p.step) / static_cast<double>(p.total);
    const int filled = static_cast<int>(frac * 30);
    const double eta = p.steps_per_second > 0 ? static_cast<double>(p.total - p.step) / p.steps_per_second : NAN;
    const std::string line = fmt::format(
        "[{}{}] {:5.1f}% {}/{}  {:.0f} steps/s  eps {:.3f}  episodes {}  mean R {}  loss {}  ETA {}",
        std::string(filled, '#'), std::string(30 - filled, '.'), 100.0 * frac, p.step, p.total, p.steps_per_second,
        p.epsilon, p.episodes, std::isnan(p.mean_episode_reward) ? "--" : fmt::format("{:.2f}", p.mean_episode_reward),
        std::isnan(p.last_loss) ? "--" : fmt::format("{:.4f}", p.last_loss), format_duration(eta));
    if (tty_) {
      std::cerr << '\r' << line << "\x1b[K" << std::flush;
    } else if (p.step % 10000 == 0 || p.step == p.total) {
      std::cerr << line << '\n';
    }
  }
  void finish() {
    if (tty_) std::cerr << '\n';
  }

 private:
  bool tty_;
};

struct TrainArgs {
  std::int64_t steps = 200000;
  std::uint64_t seed = 0;
  std::string out;
  std::string checkpoint;
  std::int64_t checkpoint_every = 10000;
  std::string resume;
  bool quiet = false;
  EnvOptions env;
};

int train(const TrainArgs& a) {
  if (a.out.empty()) throw lgl::InputError("--out: required");
  // Before hours of training: the outputs must not be directories (their folders are created on saving).
  const std::string checkpoint = a.checkpoint.empty() ? a.out + ".ckpt" : a.checkpoint;
  // Every flag and the --resume file are checked before a folder is created, so that a refused run leaves
  // nothing behind (review 30: 13 empty folders from bad flags).
  const lgl::sim::SimConfig config = make_config(a.env, a.seed);
  HighwayDqnEnv env(config);
  TrainOptions o;
  // What the checkpoint must have been trained on to be resumed (the settings that change the episodes).
  o.env = fmt::format("lanes {}, vehicles {}, density {}, duration {} s, {} traffic, {} Hz frames, {} Hz decisions",
                      config.lanes, config.vehicles_count, config.density, config.duration,
                      lgl::sim::to_string(config.traffic), config.simulation_frequency, config.policy_frequency);
  // A config file sets many more parameters (IDM, NDE, rewards...): a checksum of what it says stands for them
  // all (review 31), so an edited value is another environment, and an edited comment or layout is not (review 33).
  if (!a.env.config.empty())
    o.env += fmt::format(", config file fnv1a {:016x}",
                         lgl::fnv1a(lgl::canonical_yaml(lgl::parse_yaml(lgl::read_file(a.env.config), a.env.config))));
  o.total_timesteps = a.steps;
  o.seed = a.seed;
  o.checkpoint_path = checkpoint;
  o.checkpoint_every = a.checkpoint_every;
  DqnTrainer trainer(env, DqnParams{}, o);
  if (!a.resume.empty()) trainer.resume(a.resume);
  // Before hours of training: the outputs must be writable files (their folders are created now, and removed
  // again if a check fails).
  std::vector<std::unique_ptr<lgl::CreatedDirectories>> folders;
  for (const auto& [option, path] : {std::pair{"--out", a.out}, std::pair{"--checkpoint", checkpoint}}) {
    try {
      if (const fs::path folder = fs::path(path).parent_path(); !folder.empty())
        folders.push_back(std::make_unique<lgl::CreatedDirectories>(folder.string()));
      lgl::check_output_path(path);
    } catch (const lgl::InputError& e) {
      throw lgl::InputError(fmt::format("{}: {}", option, e.what()));
    }
  }
  if (!a.resume.empty())
    std::cerr << fmt::format("lgl-dqn: resumed {} at step {} (replay buffer refilled from empty)\n", a.resume,
                             trainer.state().num_timesteps);
  ProgressBar bar;
  const auto t0 = std::chrono::steady_clock::now();
  const std::int64_t first = trainer.state().num_timesteps;
  if (a.quiet) trainer.learn();
  else trainer.learn([&](const TrainProgress& p) { bar(p); });
  bar.finish();
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  trainer.save_checkpoint(o.checkpoint_path);
  trainer.learner().save_model(a.out);
  for (const auto& f : folders) f->keep();
  const auto& s = trainer.state();
  double mean = NAN;
  if (!s.recent_rewards.empty()) {
    mean = 0;
    for (double r : s.recent_rewards) mean += r;
    mean /= static_cast<double>(s.recent_rewards.size());
  }
  std::cout << fmt::format(
      "trained {} steps ({} this run) in {:.1f} s ({:.0f} steps/s), {} episodes, {} gradient steps, "
      "mean episode reward (last {}) {:.3f}\nmodel: {}\ncheckpoint: {}\n",
      s.num_timesteps, s.num_timesteps - first, secs, static_cast<double>(s.num_timesteps - first) / secs,
      s.episodes, s.n_updates, s.recent_rewards.size(), mean, a.out, o.checkpoint_path.string());
  return 0;
}

struct RunArgs {
  std::string agent = "dqn";
  std::string model;
  std::uint64_t seed = 0;
  int episodes = 1;
  bool quiet = false;
  bool row_json = false;
  EnvOptions env;
};

// One episode through the shared agent runner (agents::run_episode with DqnAgent), as `lgl run` drives the
// other agents.
lgl::agents::EpisodeResult run_shared_episode(const RunArgs& a, const lgl::sim::SimConfig& config, std::shared_ptr<QLearner> q) {
  lgl::sim::Simulator sim(config);
  DqnAgent agent(std::move(q));
  lgl::agents::EpisodeResult r = lgl::agents::run_episode(sim, agent, a.seed);
  r.agent = a.agent;
  r.density = config.density;
  return r;
}

int run(const RunArgs& a) {
  if (a.agent != "dqn" && a.agent != "random" && a.agent != "dqn-untrained")
    throw lgl::InputError("--agent: '" + a.agent + "' is not handled by lgl-dqn (dqn | dqn-untrained | random)");
  if (a.episodes < 1) throw lgl::InputError("--episodes: must be >= 1");
  if (a.row_json && a.episodes != 1) throw lgl::InputError("--row-json: one episode only (--episodes 1)");
  // the rows are `lgl experiment`'s, whose only DQN agent is "dqn" (it refuses rows of other agents)
  if (a.row_json && a.agent != "dqn") throw lgl::InputError("--row-json: needs --agent dqn (rows of `lgl experiment`)");
  if (a.agent != "dqn" && !a.model.empty()) throw lgl::InputError("--model: only for --agent dqn (" + a.agent + " uses none)");
  const lgl::sim::SimConfig config = make_config(a.env, a.seed);
  HighwayDqnEnv env(config);
  std::shared_ptr<QLearner> q;
  if (a.agent == "dqn") {
    if (a.model.empty()) throw lgl::InputError("--model: required with --agent dqn");
    q = std::make_shared<QLearner>(QLearner::load_model(a.model));
    if (q->obs_dim() != env.observation_size() || q->n_actions() != env.action_count())
      throw lgl::InputError(a.model + ": model dimensions do not match the Kinematics observation");
  } else if (a.agent == "dqn-untrained") {
    q = std::make_shared<QLearner>(env.observation_size(), env.action_count(), DqnParams{}, mix_seed(a.seed, 0xA11CE));
  }
  if (a.row_json) {  // the episode as one `lgl experiment` result row: what the experiment reads for DQN rows
    const auto start = std::chrono::steady_clock::now();
    const lgl::agents::EpisodeResult r = run_shared_episode(a, config, q);
    const lgl::experiment::EpisodeSpec spec{a.agent, "none", config.density, a.seed, config.duration};
    std::cout << lgl::experiment::to_json(lgl::experiment::make_row(r, spec, lgl::ms_since(start) / 1000.0)).dump() << "\n";
    return 0;
  }
  Rng rng(mix_seed(a.seed, 0xE7A1));
  int successes = 0, crashes = 0;
  double sum_speed = 0, sum_reward = 0, sum_distance = 0;
  long lane_changes = 0, rss_frames = 0, frames = 0;
  if (!a.quiet)
    std::cout << "episode seed reward steps crashed success mean_speed_mps distance_m lane_changes rss_violation_frames\n";
  for (int e = 0; e < a.episodes; ++e) {
    const std::uint64_t seed = a.seed + static_cast<std::uint64_t>(e);
    const EpisodeResult r = q ? run_greedy_episode(*q, env, seed) : run_random_episode(env, seed, rng);
    const auto& m = env.simulator().metrics();
    successes += m.success;
    crashes += m.crashed;
    sum_speed += m.mean_speed;
    sum_reward += r.total_reward;
    sum_distance += m.distance;
    lane_changes += m.lane_changes;
    rss_frames += m.rss_violation_frames;
    frames += m.frames;
    if (!a.quiet)
      std::cout << fmt::format("{} {} {:.4f} {} {} {} {:.3f} {:.1f} {} {}\n", e, seed, r.total_reward, r.steps,
                               m.crashed ? 1 : 0, m.success ? 1 : 0, m.mean_speed, m.distance, m.lane_changes,
                               m.rss_violation_frames);
  }
  if (a.episodes == 1 && q && !a.quiet) {
    // The same episode through the shared agent runner, printed like `lgl run` prints other agents.
    lgl::agents::print_summary(std::cout, run_shared_episode(a, config, q), is_paper_setting(a.env));
  }
  const double n = a.episodes;
  std::cout << fmt::format(
      "summary agent={} env={} episodes={} density={} success_rate={:.4f} crash_rate={:.4f} mean_speed_mps={:.3f} "
      "mean_reward={:.4f} mean_distance_m={:.1f} lane_changes_per_episode={:.2f} rss_violation_share={:.4f}\n",
      a.agent, a.env.config.empty() ? a.env.env : a.env.config, a.episodes, config.density, successes / n, crashes / n, sum_speed / n, sum_reward / n,
      sum_distance / n, lane_changes / n, frames ? static_cast<double>(rss_frames) / static_cast<double>(frames) : 0.0);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  set_torch_threads(1);
  CLI::App app{"lgl-dqn: the DQN baseline of lgl (stable-baselines3 DQN on highway-v0's observation and reward)"};
  app.require_subcommand(1);
  TrainArgs ta;
  auto* tr = app.add_subcommand("train-dqn", "Train a DQN agent; progress on stderr; checkpoints every K steps");
  tr->add_option("--steps", ta.steps, "Total env steps (decisions)")->capture_default_str();
  tr->add_option("--seed", ta.seed, "Seed of weights, exploration, replay sampling and episodes")->check(CLI::Range(std::int64_t{0}, std::numeric_limits<std::int64_t>::max()))->capture_default_str();
  tr->add_option("--out", ta.out, "Model file to write (network only)")->required();
  tr->add_option("--checkpoint", ta.checkpoint, "Checkpoint file (default: <out>.ckpt)");
  tr->add_option("--checkpoint-every", ta.checkpoint_every, "Env steps between checkpoints")->capture_default_str();
  tr->add_option("--resume", ta.resume, "Resume from this checkpoint");
  tr->add_flag("--quiet", ta.quiet, "No progress bar");
  add_env_options(tr, ta.env, "highway-v0");
  RunArgs ra;
  auto* rn = app.add_subcommand("run", "Evaluate the greedy DQN policy (or a baseline) and print metrics");
  rn->add_option("--agent", ra.agent, "dqn | dqn-untrained | random")->capture_default_str();
  rn->add_option("--model", ra.model, "Model file from train-dqn");
  rn->add_option("--seed", ra.seed, "Seed of the first episode (episode i uses seed + i)")->check(CLI::Range(std::int64_t{0}, std::numeric_limits<std::int64_t>::max()))->capture_default_str();
  rn->add_option("--episodes", ra.episodes, "Episodes to run")->capture_default_str();
  rn->add_flag("--quiet", ra.quiet, "Summary line only");
  rn->add_flag("--row-json", ra.row_json, "Print the episode as one `lgl experiment` result row (JSON line) only");
  add_env_options(rn, ra.env, "paper");
  int rc = 0;
  try {
    lgl::cli::make_numbers_decimal(app);
    app.parse(argc, argv);
    rc = app.got_subcommand(tr) ? train(ta) : run(ra);
  } catch (const CLI::ParseError& e) {
    if (app.exit(e) != 0) return 2;  // --help printed to standard output: checked below like any output
  } catch (const lgl::InputError& e) {
    std::cerr << "lgl-dqn: error: " << e.what() << "\n";
    return 2;
  } catch (const YAML::Exception& e) {
    std::cerr << "lgl-dqn: error: bad YAML: " << e.what() << "\n";
    return 2;
  } catch (const lgl::IoError& e) {  // the machine's failure (a full disk), not an internal one
    std::cerr << "lgl-dqn: error: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "lgl-dqn: internal error: " << e.what() << "\n";
    return 1;
  }
  if (!std::cout.flush()) {  // a full disk or a closed pipe must not pass for success
    std::cerr << "lgl-dqn: error: cannot write to standard output\n";
    return 1;
  }
  return rc;
}
