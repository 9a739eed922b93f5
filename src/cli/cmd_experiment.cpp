// lgl experiment table1 | preferences | summary: the paper's section V experiments (docs/experiment.md).
#include <cmath>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "commands.hpp"
#include "interrupt.hpp"
#include "lgl/experiment/experiment.hpp"
#include "lgl/util/error.hpp"

namespace lgl::cli {
namespace {

struct ExperimentArgs {
  std::string config_file;
  std::optional<int> episodes;
  std::optional<std::uint64_t> seed;
  std::optional<std::string> agents;
  std::optional<std::string> densities;
  std::optional<std::string> preferences;
  std::optional<std::string> out;
  std::optional<int> jobs;
  std::optional<double> duration;
  std::optional<int> horizon;
  std::optional<std::string> dqn_model;
  std::optional<std::string> dqn_binary;
  bool quiet = false;
};

std::vector<std::string> split_list(const std::string& text, const char* option) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (true) {
    const std::size_t end = text.find(',', start);
    std::string item = text.substr(start, end == std::string::npos ? std::string::npos : end - start);
    if (item.empty()) throw InputError(fmt::format("{}: empty item in '{}'", option, text));
    out.push_back(item);
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return out;
}

std::vector<double> parse_densities(const std::string& text) {
  std::vector<double> out;
  for (const std::string& item : split_list(text, "--densities")) {
    const std::optional<double> d = parse_decimal_number(item);
    if (!d || !(*d > 0.0)) throw InputError(fmt::format("--densities: '{}' is not a positive number", item));
    out.push_back(*d);
  }
  return out;
}

experiment::ExperimentConfig build_config(experiment::Study study, const ExperimentArgs& a) {
  experiment::ExperimentConfig c = experiment::default_config(study);
  // A value is named in messages where it came from: its flag, or its config file and key.
  experiment::FieldNames names;
  if (!a.config_file.empty()) c = experiment::load_config(a.config_file, c, &names);
  c.study = study;
  const auto set = [&names](auto& field, auto value, const char* key, const char* option) {
    field = std::move(value);
    names[key] = option;
  };
  if (a.episodes) set(c.episodes, *a.episodes, "episodes", "--episodes");
  if (a.seed) set(c.first_seed, *a.seed, "first_seed", "--seed");
  if (a.agents) set(c.agents, split_list(*a.agents, "--agents"), "agents", "--agents");
  if (a.densities) set(c.densities, parse_densities(*a.densities), "densities", "--densities");
  if (a.preferences) set(c.preferences, split_list(*a.preferences, "--preferences"), "preferences", "--preferences");
  if (a.out) set(c.out_dir, *a.out, "out_dir", "--out");
  if (a.jobs) set(c.jobs, *a.jobs, "jobs", "--jobs");
  if (a.duration) set(c.duration, *a.duration, "duration", "--duration");
  if (a.horizon) set(c.horizon, *a.horizon, "horizon", "--horizon");
  if (a.dqn_model) set(c.dqn_model, *a.dqn_model, "dqn_model", "--dqn-model");
  if (a.dqn_binary) set(c.dqn_binary, *a.dqn_binary, "dqn_binary", "--dqn-binary");
  experiment::validate(c, names);
  return c;
}

void run_study(experiment::Study study, const ExperimentArgs& a) {
  const experiment::ExperimentConfig c = build_config(study, a);
  const experiment::EpisodeFn fn = experiment::make_episode_fn(c);  // parses preference files, checks lgl-dqn
  const bool quiet = a.quiet;
  const InterruptScope interrupt;  // Ctrl-C: finish the running episodes, start no more
  const experiment::RunReport report = experiment::run_experiment(
      c, fn,
      [quiet](const experiment::EpisodeRow& r, int done, int total) {
        if (quiet) return;
        std::cerr << fmt::format("[{}/{}] {} {} density {} seed {}: speed {:.2f} m/s, min TTC {}, {} ({:.1f} s)\n", done,
                                 total, r.agent, r.preference, r.density, r.seed, r.mean_speed,
                                 r.min_ttc_front ? fmt::format("{:.2f} s", *r.min_ttc_front) : "inf",
                                 r.success ? "success" : (r.crashed ? "CRASH" : "not finished"), r.wall_time);
      },
      [] { return InterruptScope::requested(); });
  if (report.interrupted)
    throw Interrupted(fmt::format("interrupted: {} episodes run now and written to {}/results.jsonl ({} were there "
                                  "already); the same command resumes; no summary written",
                                  report.ran, c.out_dir, report.skipped));
  std::cerr << fmt::format("{} episodes run, {} already in {}/results.jsonl\n", report.ran, report.skipped, c.out_dir);
  std::cout << experiment::summarise_dir(c.out_dir);
  std::cout << "summary: " << c.out_dir << "/summary.json\n";
}

void add_run_options(CLI::App* cmd, ExperimentArgs& a, bool preferences) {
  cmd->add_option("--config", a.config_file,
                  preferences ? "experiment YAML (e.g. config/experiment_preferences.yaml; its relative paths are from its folder); flags override it"
                              : "experiment YAML (e.g. config/experiment_table1.yaml; its relative paths are from its folder); flags override it");
  cmd->add_option("--episodes", a.episodes, "episodes per agent, density (and preference) [paper: 64; preferences: 10]");
  cmd->add_option("--seed", a.seed, "seed of the first episode; episode i uses seed + i [default 1]")
      ->check(non_negative_int64());
  if (preferences) {
    cmd->add_option("--preferences", a.preferences, "comma list: none,pf1,...,pf5 (files <preferences_dir>/NAME.pref; default folder: lgl's data/preferences, "
                   "docs/library.md)");
  } else {
    cmd->add_option("--agents", a.agents, "comma list of lgl, lattice, idm-mobil, dqn [lgl,lattice,idm-mobil]");
  }
  cmd->add_option("--densities", a.densities,
                  preferences ? "comma list of densities [1.0]" : "comma list of densities [1.0,0.5]");
  cmd->add_option("--out", a.out, preferences ? "output directory [out/preferences]" : "output directory [out/table1]")
      ->check(non_empty_path());
  cmd->add_option("--jobs", a.jobs, "episodes run in parallel [1]");
  cmd->add_option("--duration", a.duration, "episode length [s] [60]");
  cmd->add_option("--horizon", a.horizon, fmt::format("LGL reasoning horizon H [steps] [{}]", agents::kLglHorizon));
  if (!preferences) {
    cmd->add_option("--dqn-model", a.dqn_model, "dqn: model file, {density} -> 1.0 / 0.5 / 0.25 [models/dqn_density{density}.pt]");
    cmd->add_option("--dqn-binary", a.dqn_binary, "dqn: path of the lgl-dqn program, not looked up on PATH [next to lgl]");
  }
  cmd->add_flag("--quiet", a.quiet, "no per-episode progress on stderr");
}

}  // namespace

void add_experiment_commands(CLI::App& app) {
  CLI::App* exp = app.add_subcommand("experiment", "the paper's experiments: Table I and the preference study");
  exp->require_subcommand(1);

  auto t1 = std::make_shared<ExperimentArgs>();
  CLI::App* table1 = exp->add_subcommand("table1", "run Table I's episodes (resumable) and print the table");
  add_run_options(table1, *t1, false);
  table1->callback([t1] { run_study(experiment::Study::kTable1, *t1); });

  auto pf = std::make_shared<ExperimentArgs>();
  CLI::App* prefs = exp->add_subcommand("preferences", "run LGL with each user preference Pf1..Pf5 and the baseline");
  add_run_options(prefs, *pf, true);
  prefs->callback([pf] { run_study(experiment::Study::kPreferences, *pf); });

  auto dir = std::make_shared<std::string>();
  CLI::App* summary = exp->add_subcommand("summary", "print the tables of DIR/*.jsonl as Markdown, write DIR/summary.json");
  summary->add_option("DIR", *dir, "results directory")->required();
  summary->callback([dir] { std::cout << experiment::summarise_dir(*dir); });
}

}  // namespace lgl::cli
