// Real (short) episodes through the experiment's episode function, and the command line.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <algorithm>
#include <filesystem>
#include <unistd.h>
#include <sys/wait.h>
#include <fstream>
#include <memory>
#include <string>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "../common/files.hpp"
#include "lgl/agents/lgl_agent.hpp"
#include "lgl/experiment/experiment.hpp"
#include "lgl/util/command.hpp"
#include "lgl/util/error.hpp"

namespace fs = std::filesystem;
using namespace lgl::experiment;

namespace {

nlohmann::json without_wall_time(const EpisodeRow& r) {
  nlohmann::json j = to_json(r);
  j.erase("wall_time");
  return j;
}


struct CliResult {
  int status = 0;
  std::string out;
};

CliResult run_cli(const std::string& args) {
  const lgl::CommandResult c = lgl::run_command(std::string(LGL_CLI) + " " + args + " 2>&1");
  return {c.status, c.out};
}

}  // namespace

TEST(ExperimentEpisodes, SameSeedGivesTheSameRowForEveryAgent) {
  ExperimentConfig c;
  const EpisodeFn fn = make_episode_fn(c);
  for (const char* agent : {"lgl", "lattice", "idm-mobil"}) {
    const EpisodeSpec spec{agent, "none", 1.0, 11, 3.0};
    const EpisodeRow a = fn(spec);
    const EpisodeRow b = fn(spec);
    EXPECT_EQ(without_wall_time(a), without_wall_time(b)) << agent;
    EXPECT_EQ(a.agent, agent);
    EXPECT_EQ(a.seed, 11u);
    EXPECT_EQ(a.frames, 45);  // 3 s at 15 Hz
    EXPECT_NEAR(a.sim_time, 3.0, 1e-9);
    EXPECT_TRUE(a.success) << agent;
    EXPECT_GT(a.mean_speed, 10.0);
    ASSERT_EQ(a.lane_time_share.size(), 4u);
    EXPECT_GE(a.mean_lane, 0.0);
    EXPECT_LE(a.mean_lane, 3.0);
    // The directions are the simulator's (checked against the step trace in EndToEnd).
    EXPECT_EQ(a.lane_changes_left + a.lane_changes_right, a.lane_changes) << agent;
    // Another seed is another episode.
    const EpisodeRow other = fn({agent, "none", 1.0, 12, 3.0});
    EXPECT_NE(without_wall_time(other), without_wall_time(a)) << agent;
  }
}

TEST(ExperimentEpisodes, PreferenceEpisodesDriveTheAgent) {
  ExperimentConfig c = default_config(Study::kPreferences);
  c.preferences = {"none", "pf3"};
  const EpisodeFn fn = make_episode_fn(c);
  // Seed 8, 60 s: with Pf3 (prefer the rightmost lane, lane 3) the ego keeps to the right (mean lane 0.76
  // without, 2.38 with, in the preference study of docs/experiment.md).
  const EpisodeRow base = fn({"lgl", "none", 1.0, 8, 60.0});
  const EpisodeRow pf3 = fn({"lgl", "pf3", 1.0, 8, 60.0});
  EXPECT_EQ(pf3.preference, "pf3");
  EXPECT_GT(pf3.mean_lane, base.mean_lane + 0.5);
  // Preferences are for the LGL agent only.
  EXPECT_THROW(fn({"lattice", "pf3", 1.0, 3, 3.0}), lgl::InputError);
}

TEST(ExperimentCli, BadInputExitsTwoAndWritesNothing) {
  const fs::path out = fs::temp_directory_path() / ("lgl_exp_cli_" + std::to_string(::getpid()));
  fs::remove_all(out);
  CliResult r = run_cli("experiment table1 --agents lgl,warp-drive --out " + out.string());
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("warp-drive"), std::string::npos) << r.out;
  r = run_cli("experiment table1 --densities 1.0,abc --out " + out.string());
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("abc"), std::string::npos) << r.out;
  r = run_cli("experiment table1 --config /nonexistent/exp.yaml --out " + out.string());
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("/nonexistent/exp.yaml"), std::string::npos) << r.out;
  r = run_cli("experiment preferences --preferences none,pf9 --out " + out.string());
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("pf9.pref"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(out));
  r = run_cli("experiment summary " + out.string());
  EXPECT_EQ(r.status, 2) << r.out;
}

TEST(ExperimentCli, ShortRunPrintsTableAndResumes) {
  const fs::path out = fs::temp_directory_path() / ("lgl_exp_cli_run_" + std::to_string(::getpid()));
  fs::remove_all(out);
  const std::string args = "experiment table1 --agents idm-mobil --densities 1.0 --episodes 2 --duration 2 --quiet --out " + out.string();
  CliResult r = run_cli(args);
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("| High (1.0) | IDM+MOBIL |"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("2 episodes run, 0 already"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(out / "summary.json"));
  r = run_cli(args);
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("0 episodes run, 2 already"), std::string::npos) << r.out;
  // Another duration into the same directory is refused.
  r = run_cli("experiment table1 --agents idm-mobil --densities 1.0 --episodes 2 --duration 3 --out " + out.string());
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("another config"), std::string::npos) << r.out;
  r = run_cli("experiment summary " + out.string());
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("| High (1.0) | IDM+MOBIL |"), std::string::npos) << r.out;
  fs::remove_all(out);
}

TEST(ExperimentEpisodes, DqnRowsAreReadFromLglDqnsRowJson) {
  const fs::path dir = fs::temp_directory_path() / ("lgl_exp_fake_dqn_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path model = dir / "model_1.0.pt";
  std::ofstream(model) << "not a real model";
  EpisodeRow given;
  given.agent = "dqn";
  given.density = 1.0;
  given.seed = 42;
  given.sim_time = 20.3;
  given.frames = 305;
  given.mean_speed = 27.5;
  given.min_ttc_front = 0.75;
  given.crashed = true;
  given.lane_changes = 4;
  given.lane_changes_left = 1;
  given.lane_changes_right = 3;
  given.overtakes_left = 1;
  given.overtakes_right = 2;
  given.pull_out_overtakes_left = 1;
  given.pull_out_overtakes_right = 1;
  given.lane_time_share = {0.25, 0.5, 0.25, 0.0};
  given.mean_lane = 1.0;
  given.sandwiched_time = 0.4;
  given.rss_violation_frames = 7;
  // A stand-in for lgl-dqn: lists --row-json in its help, records its arguments, prints `output` (the JSON
  // has no single quote) and exits with `status`.
  const fs::path fake = dir / "lgl-dqn", args = dir / "args";
  auto write_fake = [&](const std::string& output, int status = 0, bool knows_row_json = true) {
    std::ofstream f(fake);
    f << "#!/bin/sh\ncase \"$*\" in *--help*) echo '" << (knows_row_json ? "--row-json" : "--quiet") << "'; exit 0;; esac\n"
      << "echo \"$@\" > '" << args.string() << "'\nprintf '%s\\n' '" << output << "'\nexit " << status << "\n";
  };
  write_fake(to_json(given).dump());
  fs::permissions(fake, fs::perms::owner_all);
  ExperimentConfig c;
  c.agents = {"dqn"};
  c.densities = {1.0};
  c.dqn_binary = fake.string();
  c.dqn_model = (dir / "model_{density}.pt").string();
  const EpisodeFn fn = make_episode_fn(c);
  EpisodeRow r = fn({"dqn", "none", 1.0, 42, 20.3});
  EXPECT_GT(r.wall_time, 0.0);
  r.wall_time = given.wall_time;
  EXPECT_EQ(to_json(r), to_json(given));
  std::string argv;
  std::getline(std::ifstream(args), argv);
  EXPECT_EQ(argv, "run --agent dqn --model " + model.string() +
                      " --env paper --density 1 --duration 20.3 --seed 42 --episodes 1 --row-json");
  // Anything but the requested episode's row is a failure of lgl-dqn (not an input error).
  auto fails_as_runtime_error = [&](const EpisodeSpec& spec) {
    try {
      (void)fn(spec);
    } catch (const lgl::InputError&) {
      return false;
    } catch (const std::runtime_error&) {
      return true;
    }
    return false;
  };
  write_fake("agent dqn  density 1  seed 42");  // not JSON
  EXPECT_TRUE(fails_as_runtime_error({"dqn", "none", 1.0, 42, 20.3}));
  write_fake("{\"agent\": \"dqn\"}");  // a row without its fields
  EXPECT_TRUE(fails_as_runtime_error({"dqn", "none", 1.0, 42, 20.3}));
  write_fake(to_json(given).dump());
  EXPECT_TRUE(fails_as_runtime_error({"dqn", "none", 1.0, 43, 20.3}));  // another seed
  given.crashed = false;
  write_fake(to_json(given).dump());
  EXPECT_TRUE(fails_as_runtime_error({"dqn", "none", 1.0, 42, 60.0}));  // 20.3 s without a crash: too short
  write_fake(to_json(given).dump(), 2);
  EXPECT_TRUE(fails_as_runtime_error({"dqn", "none", 1.0, 42, 20.3}));  // lgl-dqn failed
  // Before anything runs: a model missing for a density, or an lgl-dqn without --row-json, is an input error.
  c.densities = {0.5};
  EXPECT_THROW((void)make_episode_fn(c), lgl::InputError);
  c.densities = {1.0};
  write_fake(to_json(given).dump(), 0, false);
  EXPECT_THROW((void)make_episode_fn(c), lgl::InputError);
  fs::remove_all(dir);
}

// Ctrl-C stops a run between episodes: exit 130, a message, every row written whole (the running episode is
// finished and written), no summary; the same command then resumes where it stopped.
TEST(ExperimentCli, AnInterruptStopsBetweenEpisodesAndTheRunResumes) {
  const fs::path out = fs::temp_directory_path() / ("lgl_exp_cli_int_" + std::to_string(::getpid()));
  fs::remove_all(out);
  const std::string run = std::string(LGL_CLI) +
                          " experiment table1 --agents idm-mobil --densities 1.0 --duration 10 --quiet --out " +
                          out.string() + " --episodes ";
  // 5000 episodes take minutes: the signal comes long before the end
  const lgl::CommandResult c =
      lgl::run_command("(" + run + "5000 2>&1 & p=$!; sleep 0.5; kill -INT $p; wait $p; echo \"rc=$?\")");
  ASSERT_NE(c.out.find("rc=130"), std::string::npos) << c.out;
  const std::string marker = "lgl: interrupted: ";
  const std::size_t at = c.out.find(marker);
  ASSERT_NE(at, std::string::npos) << c.out;
  const int ran = std::stoi(c.out.substr(at + marker.size()));
  EXPECT_GT(ran, 0) << c.out;
  EXPECT_LT(ran, 5000) << c.out;
  EXPECT_FALSE(fs::exists(out / "summary.json"));
  std::ifstream in(out / "results.jsonl");
  std::string line;
  int rows = -1;  // the header
  while (std::getline(in, line)) {
    EXPECT_TRUE(nlohmann::json::accept(line)) << line;
    ++rows;
  }
  EXPECT_EQ(rows, ran);
  const CliResult again = run_cli(run.substr(std::string(LGL_CLI).size() + 1) + std::to_string(ran + 2));
  EXPECT_EQ(again.status, 0) << again.out;
  EXPECT_NE(again.out.find(fmt::format("2 episodes run, {} already", ran)), std::string::npos) << again.out;
  fs::remove_all(out);
}

// A bad value is named by the flag that gave it (it was named as the config key: "episodes: must be ..."), or by
// its config file and key; also when a check spans both (first_seed from the file, episodes from the flag).
TEST(ExperimentCli, MessagesNameTheFlagOrTheConfigKey) {
  const fs::path out = fs::temp_directory_path() / ("lgl_exp_cli_names_" + std::to_string(::getpid()));
  fs::remove_all(out);
  for (const char* flag : {"--episodes 0", "--jobs 0", "--horizon 0", "--duration 0"}) {
    const CliResult r = run_cli(std::string("experiment table1 ") + flag + " --out " + out.string());
    EXPECT_EQ(r.status, 2) << flag << ": " << r.out;
    const std::string name = std::string(flag).substr(0, std::string(flag).find(' '));
    EXPECT_NE(r.out.find("lgl: error: " + name + ": must be"), std::string::npos) << flag << ": " << r.out;
  }
  fs::create_directories(out);
  const fs::path cfg = out / "c.yaml";
  std::ofstream(cfg) << "first_seed: 9223372036854775000\n";
  const CliResult both = run_cli("experiment table1 --config " + cfg.string() + " --episodes 1000 --out " + out.string());
  EXPECT_EQ(both.status, 2) << both.out;
  EXPECT_NE(both.out.find("lgl: error: " + cfg.string() + ": first_seed: first_seed + episodes"), std::string::npos)
      << both.out;
  EXPECT_FALSE(fs::exists(out / "results.jsonl"));
  fs::remove_all(out);
}

// A config file's values are checked once the flags have applied (precedence: defaults < --config < flags): a
// flag replaces a bad file value (`jobs: 0` with --jobs 1), and the whole-plan bound is the plan that runs, not
// the file's episodes times the built-in agents and densities. A bad value that stays names its file and key.
TEST(ExperimentCli, FlagsOverrideAConfigsValuesBeforeTheyAreChecked) {
  const fs::path out = fs::temp_directory_path() / ("lgl_exp_cli_merge_" + std::to_string(::getpid()));
  fs::remove_all(out);
  fs::create_directories(out);
  const fs::path cfg = out / "c.yaml";
  std::ofstream(cfg) << "episodes: 600000\njobs: 0\n";
  const std::string run = "experiment table1 --config " + cfg.string() + " --out " + (out / "o").string() + " --quiet ";
  const CliResult ok = run_cli(run + "--episodes 1 --jobs 1 --agents idm-mobil --densities 1.0 --duration 0.5");
  EXPECT_EQ(ok.status, 0) << ok.out;
  EXPECT_NE(ok.out.find("1 episodes run"), std::string::npos) << ok.out;
  const CliResult jobs = run_cli(run + "--episodes 1");
  EXPECT_EQ(jobs.status, 2) << jobs.out;
  EXPECT_NE(jobs.out.find("lgl: error: " + cfg.string() + ": jobs: must be in 1..64, got 0"), std::string::npos) << jobs.out;
  const CliResult plan = run_cli(run + "--jobs 1");  // the built-in 3 agents x 2 densities stay
  EXPECT_EQ(plan.status, 2) << plan.out;
  EXPECT_NE(plan.out.find("lgl: error: " + cfg.string() + ": episodes: 600000 per group times 6 groups"), std::string::npos)
      << plan.out;
  fs::remove_all(out);
}

// --dqn-binary NAME without a slash is the file NAME in the working directory, checked and run alike: the check
// found ./lgl-dqn, but the shell ran the lgl-dqn on PATH (here a decoy that fails and leaves a mark).
TEST(ExperimentEpisodes, ADqnBinaryWithoutASlashIsTheFileCheckedAndRun) {
  const fs::path dir = fs::temp_directory_path() / ("lgl_exp_dqn_name_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "on_path");
  EpisodeRow row;
  row.agent = "dqn";
  row.density = 1.0;
  row.seed = 5;
  row.sim_time = 2.0;
  row.frames = 30;
  row.success = true;
  row.lane_time_share = {0.0, 1.0, 0.0, 0.0};
  row.mean_lane = 1.0;
  {
    std::ofstream f(dir / "lgl-dqn");  // lists --row-json in its help; prints the row
    f << "#!/bin/sh\ncase \"$*\" in *--help*) echo '--row-json'; exit 0;; esac\nprintf '%s\\n' '" << to_json(row).dump() << "'\n";
  }
  std::ofstream(dir / "on_path" / "lgl-dqn") << "#!/bin/sh\ntouch '" << (dir / "decoy_ran").string() << "'\nexit 1\n";
  std::ofstream(dir / "model.pt") << "a stand-in";
  for (const fs::path& p : {dir / "lgl-dqn", dir / "on_path" / "lgl-dqn"}) fs::permissions(p, fs::perms::owner_all);
  const fs::path cwd = fs::current_path();
  const lgl::test::PathPrefix on_path(dir / "on_path");  // a decoy lgl-dqn first on PATH
  fs::current_path(dir);
  ExperimentConfig c;
  c.agents = {"dqn"};
  c.densities = {1.0};
  c.dqn_binary = "lgl-dqn";
  c.dqn_model = (dir / "model.pt").string();
  std::string error;
  EpisodeRow got;
  try {
    const EpisodeFn fn = make_episode_fn(c);
    fs::current_path(cwd);  // the file is found where it was checked, whatever the working directory is now
    got = fn({"dqn", "none", 1.0, 5, 2.0});
  } catch (const std::exception& e) {
    error = e.what();
  }
  fs::current_path(cwd);
  EXPECT_EQ(error, "");
  EXPECT_FALSE(fs::exists(dir / "decoy_ran"));
  got.wall_time = row.wall_time;
  EXPECT_EQ(to_json(got), to_json(row));
  // a name that is no file here is named where it was looked for, with the reason PATH was not searched
  c.dqn_binary = "no-such-lgl-dqn";
  try {
    (void)make_episode_fn(c);
    ADD_FAILURE() << "a missing lgl-dqn passed";
  } catch (const lgl::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("not found at '" + (cwd / "no-such-lgl-dqn").string() +
                                         "' (dqn_binary 'no-such-lgl-dqn' is a path, relative to the working "
                                         "directory; PATH is not searched;"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

// A second YAML document in an experiment config is an error (its keys were dropped: `episodes: 5` ran 1).
TEST(ExperimentCli, ASecondYamlDocumentIsAnError) {
  const fs::path out = fs::temp_directory_path() / ("lgl_exp_cli_docs_" + std::to_string(::getpid()));
  fs::remove_all(out);
  fs::create_directories(out);
  const fs::path cfg = out / "multi.yaml";
  std::ofstream(cfg) << "agents: [idm-mobil]\nepisodes: 1\nduration: 1\n---\nepisodes: 5\n";
  const CliResult r = run_cli("experiment table1 --config " + cfg.string() + " --out " + (out / "o").string());
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find(cfg.string() + ":4:1: a second YAML document"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(out / "o"));
  fs::remove_all(out);
}

// A failed write of a row (a full disk; here the file size limit of `ulimit -f`, which binds root too) is the
// machine's failure: exit 1 with "lgl: error: <file>: cannot write: ...", not an "internal error"; no summary, and
// the next run cuts the partial row and runs what is missing.
TEST(ExperimentCli, AFailedWriteOfARowIsAnErrorAndTheRunResumes) {
  const fs::path out = fs::temp_directory_path() / ("lgl_exp_cli_full_" + std::to_string(::getpid()));
  fs::remove_all(out);
  const std::string args = "experiment table1 --agents idm-mobil --densities 1.0 --episodes 3 --duration 1 --quiet --out " +
                           out.string();
  // 512 bytes: room for the header (about 250), not for the first row too (about 450); SIGXFSZ ignored, so
  // that the write fails (EFBIG) instead of ending the process
  const lgl::CommandResult full =
      lgl::run_command("trap '' XFSZ; ulimit -f 1; exec " + std::string(LGL_CLI) + " " + args + " 2>&1");
  EXPECT_EQ(full.status, 1) << full.out;
  const fs::path file = out / "results.jsonl";
  EXPECT_NE(full.out.find("lgl: error: " + file.string() + ": cannot write: File too large"), std::string::npos)
      << full.out;
  EXPECT_EQ(full.out.find("internal error"), std::string::npos) << full.out;
  EXPECT_FALSE(fs::exists(out / "summary.json"));
  EXPECT_TRUE(read_results(file.string()).torn_tail);  // the header and part of a row
  const CliResult again = run_cli(args);
  EXPECT_EQ(again.status, 0) << again.out;
  EXPECT_NE(again.out.find("3 episodes run, 0 already"), std::string::npos) << again.out;
  EXPECT_EQ(read_results(file.string()).rows.size(), 3u);
  fs::remove_all(out);
}

// A results header nested 300000 deep is an input error (exit 2) naming the file and key; it crashed lgl with
// SIGSEGV in nlohmann's recursive copy, in `summary DIR` and in a run on that folder.
TEST(ExperimentCli, ADeeplyNestedHeaderIsAnInputErrorNotACrash) {
  const fs::path out = fs::temp_directory_path() / ("lgl_exp_cli_deep_" + std::to_string(::getpid()));
  fs::remove_all(out);
  fs::create_directories(out);
  const fs::path file = out / "results.jsonl";
  const std::string text = R"({"header":{"study":"table1","row_format":3,"duration":60.0,"note":)" +
                           std::string(300000, '[') + std::string(300000, ']') + "}}\n";
  std::ofstream(file, std::ios::binary) << text;
  for (const std::string& args : {"experiment summary " + out.string(),
                                 "experiment table1 --agents idm-mobil --episodes 1 --quiet --out " + out.string()}) {
    const CliResult r = run_cli(args);
    EXPECT_EQ(r.status, 2) << args << ": " << r.out.substr(0, 300);
    EXPECT_NE(r.out.find("lgl: error: " + file.string() + ":1: header: note: expected a number"), std::string::npos)
        << args << ": " << r.out.substr(0, 300);
  }
  EXPECT_EQ(lgl::test::slurp(file), text);
  fs::remove_all(out);
}
