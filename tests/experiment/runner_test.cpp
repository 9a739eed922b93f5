// The experiment runner: one complete row per finished episode, crash safety, resume, config checks.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <unistd.h>
#include <atomic>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "../common/files.hpp"
#include "lgl/experiment/experiment.hpp"
#include "lgl/util/error.hpp"
#include "lgl/util/version.hpp"

namespace fs = std::filesystem;
using namespace lgl::experiment;

namespace {

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("lgl_exp_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  return d;
}

using lgl::test::slurp;

// A fake episode whose row is a pure function of the spec (no simulator).
EpisodeRow fake_row(const EpisodeSpec& s) {
  EpisodeRow r;
  r.agent = s.agent;
  r.preference = s.preference;
  r.density = s.density;
  r.seed = s.seed;
  r.sim_time = s.duration;
  r.frames = static_cast<int>(s.duration * 15);
  r.mean_speed = 20.0 + static_cast<double>(s.seed);
  r.min_ttc_front = 1.0 + 0.25 * static_cast<double>(s.seed);
  r.success = true;
  r.lane_time_share = {0.25, 0.25, 0.25, 0.25};
  r.sandwiched_time = 0.5;
  return r;
}

ExperimentConfig small_config(const fs::path& out, int episodes = 5) {
  ExperimentConfig c;
  c.agents = {"lgl", "idm-mobil"};
  c.densities = {1.0};
  c.episodes = episodes;
  c.first_seed = 100;
  c.duration = 2.0;
  c.out_dir = out.string();
  return c;
}

// Every line ends with '\n' and parses; returns the number of row lines (header excluded).
int complete_rows(const fs::path& file) {
  const std::string text = slurp(file);
  EXPECT_FALSE(text.empty());
  EXPECT_EQ(text.back(), '\n');
  std::istringstream in(text);
  int lines = 0;
  for (std::string line; std::getline(in, line);) {
    EXPECT_TRUE(nlohmann::json::accept(line)) << line;
    ++lines;
  }
  return lines - 1;
}

}  // namespace

TEST(ExperimentRunner, PlanUsesExplicitSeedsForEveryAgent) {
  ExperimentConfig c = small_config("/nonexistent", 3);
  c.densities = {1.0, 0.5};
  const auto plan = plan_episodes(c);
  ASSERT_EQ(plan.size(), 2u * 2u * 3u);
  std::multiset<std::uint64_t> seeds;
  for (const auto& s : plan) {
    seeds.insert(s.seed);
    EXPECT_EQ(s.preference, "none");
    EXPECT_DOUBLE_EQ(s.duration, 2.0);
  }
  // Seeds 100, 101, 102, each once per (agent, density) pair.
  EXPECT_EQ(seeds.count(100), 4u);
  EXPECT_EQ(seeds.count(102), 4u);
  EXPECT_EQ(seeds.count(103), 0u);
}

TEST(ExperimentRunner, CrashAfterKRowsLeavesExactlyKCompleteRowsAndResumeRunsTheRest) {
  const fs::path out = fresh_dir("crash");
  const ExperimentConfig c = small_config(out);  // 2 agents x 5 seeds = 10 episodes
  const int k = 4;
  int calls = 0;
  const EpisodeFn crashing = [&](const EpisodeSpec& s) -> EpisodeRow {
    if (calls++ == k) throw std::runtime_error("simulated crash");
    return fake_row(s);
  };
  EXPECT_THROW(run_experiment(c, crashing), std::runtime_error);
  const fs::path file = out / "results.jsonl";
  EXPECT_EQ(complete_rows(file), k);
  const ResultsFile before = read_results(file.string());
  ASSERT_EQ(before.rows.size(), static_cast<std::size_t>(k));
  EXPECT_FALSE(before.torn_tail);

  std::set<std::pair<std::string, std::uint64_t>> present, rerun;
  for (const EpisodeRow& r : before.rows) present.insert({r.agent, r.seed});
  const EpisodeFn recording = [&](const EpisodeSpec& s) {
    rerun.insert({s.agent, s.seed});
    return fake_row(s);
  };
  const RunReport report = run_experiment(c, recording);
  EXPECT_EQ(report.skipped, k);
  EXPECT_EQ(report.ran, 10 - k);
  EXPECT_EQ(rerun.size(), static_cast<std::size_t>(10 - k));
  for (const auto& key : rerun) EXPECT_EQ(present.count(key), 0u) << key.first << " " << key.second;
  EXPECT_EQ(complete_rows(file), 10);
  // A third run has nothing left to do.
  int third = 0;
  const RunReport again = run_experiment(c, [&](const EpisodeSpec& s) {
    ++third;
    return fake_row(s);
  });
  EXPECT_EQ(third, 0);
  EXPECT_EQ(again.skipped, 10);
  fs::remove_all(out);
}

TEST(ExperimentRunner, TornLastLineIsDroppedAndItsEpisodeRerun) {
  const fs::path out = fresh_dir("torn");
  const ExperimentConfig c = small_config(out, 3);
  int calls = 0;
  EXPECT_THROW(run_experiment(c,
                              [&](const EpisodeSpec& s) -> EpisodeRow {
                                if (calls++ == 2) throw std::runtime_error("crash");
                                return fake_row(s);
                              }),
               std::runtime_error);
  const fs::path file = out / "results.jsonl";
  // A crash in the middle of a write: half of a row, no newline.
  const std::string full = to_json(fake_row({"lgl", "none", 1.0, 102, 2.0})).dump();
  {
    std::ofstream f(file, std::ios::app | std::ios::binary);
    f << full.substr(0, full.size() / 2);
  }
  const ResultsFile torn = read_results(file.string());
  EXPECT_TRUE(torn.torn_tail);
  EXPECT_EQ(torn.rows.size(), 2u);
  std::vector<std::uint64_t> rerun;
  const RunReport report = run_experiment(c, [&](const EpisodeSpec& s) {
    rerun.push_back(s.seed);
    return fake_row(s);
  });
  EXPECT_EQ(report.skipped, 2);
  EXPECT_EQ(report.ran, 4);
  EXPECT_EQ(complete_rows(file), 6);
  EXPECT_FALSE(read_results(file.string()).torn_tail);
  fs::remove_all(out);
}

TEST(ExperimentRunner, ParallelJobsWriteCompleteRowsAndStopOnFailure) {
  const fs::path out = fresh_dir("jobs");
  ExperimentConfig c = small_config(out, 6);
  c.jobs = 2;
  std::atomic<int> calls{0};
  EXPECT_THROW(run_experiment(c,
                              [&](const EpisodeSpec& s) -> EpisodeRow {
                                if (s.agent == "idm-mobil" && s.seed == 102) throw std::runtime_error("crash");
                                ++calls;
                                return fake_row(s);
                              }),
               std::runtime_error);
  const fs::path file = out / "results.jsonl";
  const int written = complete_rows(file);
  EXPECT_EQ(written, calls.load());  // every finished episode was written, and only those
  const RunReport report = run_experiment(c, fake_row);
  EXPECT_EQ(report.skipped + report.ran, 12);
  EXPECT_EQ(complete_rows(file), 12);
  std::set<std::pair<std::string, std::uint64_t>> keys;
  for (const EpisodeRow& r : read_results(file.string()).rows) keys.insert({r.agent, r.seed});
  EXPECT_EQ(keys.size(), 12u);
  fs::remove_all(out);
}

TEST(ExperimentRunner, RowJsonRoundTrip) {
  EpisodeRow r = fake_row({"lattice", "pf3", 0.5, 7, 60.0});
  r.min_ttc_rear.reset();
  r.crashed = true;
  r.overtakes_right = 3;
  r.lane_changes_left = 2;
  r.mean_lane = 1.25;
  const EpisodeRow back = row_from_json(nlohmann::json::parse(to_json(r).dump()), "test");
  EXPECT_EQ(to_json(back), to_json(r));
  EXPECT_FALSE(back.min_ttc_rear.has_value());
  EXPECT_DOUBLE_EQ(*back.min_ttc_front, *r.min_ttc_front);
  // a row of an agent the runner does not have (a hand-edited or foreign file) is refused, not tabulated
  nlohmann::json j = to_json(r);
  j["agent"] = "latice";
  try {
    (void)row_from_json(j, "f.jsonl:2");
    FAIL() << "expected lgl::InputError";
  } catch (const lgl::InputError& e) {
    EXPECT_EQ(std::string(e.what()), "f.jsonl:2: field 'agent': unknown agent 'latice' (expected lgl, lattice, idm-mobil or dqn)");
  }
}

TEST(ExperimentRunner, ResultsFileOfAnotherConfigIsRefusedAndLeftUnchanged) {
  const fs::path out = fresh_dir("fingerprint");
  ExperimentConfig c = small_config(out, 2);
  run_experiment(c, fake_row);
  const fs::path file = out / "results.jsonl";
  const std::string before = slurp(file);
  c.duration = 3.0;
  int calls = 0;
  try {
    run_experiment(c, [&](const EpisodeSpec& s) {
      ++calls;
      return fake_row(s);
    });
    FAIL() << "expected lgl::InputError";
  } catch (const lgl::InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("results.jsonl"), std::string::npos) << what;
    EXPECT_NE(what.find("duration"), std::string::npos) << what;
  }
  EXPECT_EQ(calls, 0);
  EXPECT_EQ(slurp(file), before);
  // More episodes / agents of the same config extend the file instead.
  c.duration = 2.0;
  c.episodes = 3;
  EXPECT_EQ(run_experiment(c, fake_row).ran, 2);
  fs::remove_all(out);
}

TEST(ExperimentRunner, MalformedResultsFilesAreInputErrorsNamingTheLine) {
  const fs::path out = fresh_dir("malformed");
  fs::create_directories(out);
  const fs::path file = out / "results.jsonl";
  {
    std::ofstream f(file);
    f << "{\"agent\":\"lgl\"}\n";
  }
  EXPECT_THROW(read_results(file.string()), lgl::InputError);
  const ExperimentConfig c = small_config(out, 1);
  EXPECT_THROW(run_experiment(c, fake_row), lgl::InputError);
  {
    std::ofstream f(file);
    f << nlohmann::json{{"header", fingerprint(c)}}.dump() << "\n"
      << to_json(fake_row({"lgl", "none", 1.0, 100, 2.0})).dump() << "\n"
      << "{\"agent\": 3}\n";
  }
  const std::string before = slurp(file);
  try {
    read_results(file.string());
    FAIL() << "expected lgl::InputError";
  } catch (const lgl::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("results.jsonl:3"), std::string::npos) << e.what();
  }
  EXPECT_THROW(run_experiment(c, fake_row), lgl::InputError);
  EXPECT_EQ(slurp(file), before);
  fs::remove_all(out);
}

TEST(ExperimentConfigCheck, BadValuesNameTheField) {
  auto message = [](const ExperimentConfig& c) -> std::string {
    try {
      validate(c);
    } catch (const lgl::InputError& e) {
      return e.what();
    }
    return "";
  };
  ExperimentConfig c;
  EXPECT_EQ(message(c), "");
  c.agents = {"lgl", "rl-magic"};
  EXPECT_NE(message(c).find("rl-magic"), std::string::npos);
  c = {};
  c.agents = {"lgl", "lgl"};
  EXPECT_NE(message(c).find("twice"), std::string::npos);
  // the simulator's range, before any episode runs (1e-5 used to fail in the first episode's Simulator)
  for (double d : {0.0, -0.5, 1e-5, 1e300, std::nan(""), std::numeric_limits<double>::infinity()}) {
    c = {};
    c.densities = {1.0, d};
    EXPECT_NE(message(c).find("densities[1]: must be in [0.01, 100]"), std::string::npos) << d;
  }
  for (int episodes : {0, 1000001, std::numeric_limits<int>::max()}) {  // the largest ended in std::bad_alloc
    c = {};
    c.episodes = episodes;
    EXPECT_NE(message(c).find("episodes: must be in 1..1000000"), std::string::npos) << episodes;
  }
  c = {};  // the bound holds for the whole plan too: a million per group times four agents and two densities
  c.agents = {"lgl", "lattice", "idm-mobil", "dqn"};
  c.densities = {1.0, 0.5};
  c.episodes = 125000;  // exactly 1e6 in all
  EXPECT_EQ(message(c).find("episodes"), std::string::npos) << message(c);
  c.episodes = 125001;
  EXPECT_NE(message(c).find("episodes: 125001 per group times 8 groups (agents x densities) is more than 1000000"),
            std::string::npos) << message(c);
  for (double w3 : {-1.0, 2e6, std::nan("")}) {  // named by the config's key, not the reasoner's weights.w3
    c = {};
    c.w3 = w3;
    EXPECT_EQ(message(c).rfind("w3: must be ", 0), 0u) << message(c);
  }
  c = {};
  c.duration = -1.0;
  EXPECT_NE(message(c).find("duration"), std::string::npos);
  c = {};
  c.jobs = 0;
  EXPECT_NE(message(c).find("jobs"), std::string::npos);
  c = default_config(Study::kPreferences);
  EXPECT_EQ(message(c), "");
  c.agents = {"lattice"};
  EXPECT_NE(message(c).find("lgl only"), std::string::npos);
}

TEST(ExperimentConfigCheck, YamlConfigIsReadAndBadFilesAreNamed) {
  const fs::path out = fresh_dir("yaml");
  fs::create_directories(out);
  const fs::path good = out / "good.yaml";
  {
    std::ofstream f(good);
    f << "agents: [lattice, idm-mobil]\ndensities: [0.5]\nepisodes: 3\nfirst_seed: 9\nduration: 4.5\n"
         "out_dir: somewhere\njobs: 2\nhorizon: 6\ntime_budget: 0\nw3: 0.5\n";
  }
  const ExperimentConfig c = load_config(good.string(), ExperimentConfig{});
  EXPECT_EQ(c.agents, (std::vector<std::string>{"lattice", "idm-mobil"}));
  EXPECT_EQ(c.densities, std::vector<double>{0.5});
  EXPECT_EQ(c.episodes, 3);
  EXPECT_EQ(c.first_seed, 9u);
  EXPECT_DOUBLE_EQ(c.duration, 4.5);
  EXPECT_EQ(c.out_dir, (out / "somewhere").string());  // relative to the file's folder
  EXPECT_EQ(c.jobs, 2);
  EXPECT_EQ(c.horizon, 6);
  EXPECT_DOUBLE_EQ(c.w3, 0.5);

  auto message = [](const std::string& path) -> std::string {
    try {
      load_config(path, ExperimentConfig{});
    } catch (const lgl::InputError& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_NE(message((out / "missing.yaml").string()).find("missing.yaml"), std::string::npos);
  const fs::path unknown = out / "unknown.yaml";
  std::ofstream(unknown) << "episodes: 3\nepsiodes: 4\n";
  EXPECT_NE(message(unknown.string()).find("epsiodes"), std::string::npos);
  const fs::path twice = out / "twice.yaml";  // the second would silently win
  std::ofstream(twice) << "episodes: 3\nhorizon: 8\nepisodes: 30\n";
  EXPECT_EQ(message(twice.string()), twice.string() + ":3:1: episodes: duplicate key");
  const fs::path badval = out / "badval.yaml";
  std::ofstream(badval) << "episodes: many\n";
  const std::string m = message(badval.string());
  EXPECT_NE(m.find("badval.yaml"), std::string::npos) << m;
  EXPECT_NE(m.find("episodes"), std::string::npos) << m;
  const fs::path range = out / "range.yaml";  // a value of the right type out of range: named with its file
  std::ofstream(range) << "horizon: 100000\n";
  EXPECT_NE(message(range.string()).find("range.yaml: horizon: must be in 1..64"), std::string::npos)
      << message(range.string());
  EXPECT_NE(message(out.string()).find("is a directory"), std::string::npos);
  const fs::path notlist = out / "notlist.yaml";
  std::ofstream(notlist) << "densities: 1.0\n";
  EXPECT_NE(message(notlist.string()).find("densities"), std::string::npos);
  // The shipped config is valid.
  EXPECT_NO_THROW(validate(load_config(std::string(LGL_DATA_DIR) + "/../config/experiment_table1.yaml", {})));
  EXPECT_NO_THROW(validate(load_config(std::string(LGL_DATA_DIR) + "/../config/experiment_preferences.yaml",
                                       default_config(Study::kPreferences))));
  fs::remove_all(out);
}

TEST(ExperimentConfigCheck, UnreadablePreferenceFileFailsBeforeAnythingIsWritten) {
  const fs::path out = fresh_dir("badpref");
  ExperimentConfig c = default_config(Study::kPreferences);
  c.preferences = {"none", "pf_does_not_exist"};
  c.out_dir = out.string();
  try {
    (void)make_episode_fn(c);
    FAIL() << "expected lgl::InputError";
  } catch (const lgl::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("pf_does_not_exist.pref"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(out));
  // A malformed preference file is a parse error naming the file.
  fs::create_directories(out);
  std::ofstream(out / "broken.pref") << "-1 : F on(ego,\n";
  c.preferences_dir = out.string();
  c.preferences = {"broken"};
  try {
    (void)make_episode_fn(c);
    FAIL() << "expected lgl::InputError";
  } catch (const lgl::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("broken.pref"), std::string::npos) << e.what();
  }
  // Files that parse but cannot work in an episode: no entries, a car the perception never names, a directory.
  std::ofstream(out / "empty.pref") << "# nothing\n";
  std::ofstream(out / "named.pref") << "1 : F on(ego, leftmost)\n-1 : F on(zz, 1)\n";
  fs::create_directories(out / "dir.pref");
  const std::vector<std::pair<std::string, std::string>> cases{
      {"empty", "empty.pref: no preference entries"}, {"named", "named.pref:2: names car 'zz'"}, {"dir", "is a directory"}};
  for (const auto& [name, expected] : cases) {
    c.preferences = {name};
    try {
      (void)make_episode_fn(c);
      ADD_FAILURE() << name << ": expected lgl::InputError";
    } catch (const lgl::InputError& e) {
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
    }
  }
  fs::remove_all(out);
}

// A relative path in a config file is relative to the file's folder, so that a config works from any working
// directory: the shipped preference config's data/preferences worked only from the repository root. An absolute
// path and an empty one (dqn_binary: next to lgl) stay as they are.
TEST(ExperimentConfigCheck, RelativePathsInAConfigAreFromItsFolder) {
  const fs::path dir = fresh_dir("config_paths");
  fs::create_directories(dir / "cfg");
  std::ofstream(dir / "cfg" / "x.yaml") << "out_dir: out\npreferences_dir: ../prefs\ndqn_binary: lgl-dqn\n"
                                           "dqn_model: m/dqn_{density}.pt\n";
  const ExperimentConfig c = load_config((dir / "cfg" / "x.yaml").string(), ExperimentConfig{});
  EXPECT_EQ(c.out_dir, (dir / "cfg" / "out").string());
  EXPECT_EQ(c.preferences_dir, (dir / "cfg" / "../prefs").string());
  EXPECT_EQ(c.dqn_binary, (dir / "cfg" / "lgl-dqn").string());
  EXPECT_EQ(c.dqn_model, (dir / "cfg" / "m/dqn_{density}.pt").string());
  std::ofstream(dir / "cfg" / "abs.yaml") << "out_dir: /abs/out\ndqn_binary: \"\"\n";
  const ExperimentConfig a = load_config((dir / "cfg" / "abs.yaml").string(), ExperimentConfig{});
  EXPECT_EQ(a.out_dir, "/abs/out");
  EXPECT_EQ(a.dqn_binary, "");
  // The shipped configs name the repository's data, models and out/ wherever lgl runs: each preference file
  // of the study is found and parses.
  const std::string shipped = std::string(LGL_DATA_DIR) + "/../config/";
  const ExperimentConfig p = load_config(shipped + "experiment_preferences.yaml", default_config(Study::kPreferences));
  EXPECT_TRUE(fs::equivalent(p.preferences_dir, std::string(LGL_DATA_DIR) + "/preferences")) << p.preferences_dir;
  EXPECT_NO_THROW((void)make_episode_fn(p));
  EXPECT_EQ(fs::path(p.out_dir).lexically_normal(), (fs::path(LGL_DATA_DIR) / "../out/preferences").lexically_normal());
  const ExperimentConfig t = load_config(shipped + "experiment_table1.yaml", ExperimentConfig{});
  EXPECT_EQ(fs::path(t.dqn_model).lexically_normal(), (fs::path(LGL_DATA_DIR) / "../models/dqn_density{density}.pt").lexically_normal());
  EXPECT_EQ(t.dqn_binary, "");
  fs::remove_all(dir);
}

TEST(ExperimentConfigCheck, DqnNeedsTheProgram) {
  ExperimentConfig c;
  c.agents = {"dqn"};
  c.dqn_binary = "/nonexistent/lgl-dqn";
  try {
    (void)make_episode_fn(c);
    FAIL() << "expected lgl::InputError";
  } catch (const lgl::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/lgl-dqn"), std::string::npos) << e.what();
  }
}

TEST(ExperimentConfigCheck, ACorruptDqnModelFailsBeforeAnyEpisode) {
  const fs::path dqn = fs::path(LGL_CLI).parent_path() / "lgl-dqn";
  if (!fs::exists(dqn)) GTEST_SKIP() << "built without libtorch: no lgl-dqn";
  const fs::path dir = fresh_dir("corrupt_model");
  fs::create_directories(dir);
  std::ofstream(dir / "m.pt") << "garbage";
  ExperimentConfig c;
  c.agents = {"dqn"};
  c.densities = {1.0};
  c.dqn_binary = dqn.string();
  c.dqn_model = (dir / "m.pt").string();
  try {
    (void)make_episode_fn(c);
    FAIL() << "expected lgl::InputError";
  } catch (const lgl::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("m.pt' does not load"), std::string::npos) << e.what();
  }
  // the shipped model passes the same probe (a probe lgl-dqn rejected would fail every DQN experiment)
  c.dqn_model = std::string(LGL_DATA_DIR) + "/../models/dqn_density{density}.pt";
  EXPECT_NO_THROW((void)make_episode_fn(c));
  fs::remove_all(dir);
}

namespace {

// A two-episode preference study of lgl over `sets`, its .pref files in `prefs`.
ExperimentConfig preference_config(const fs::path& out, const fs::path& prefs, std::vector<std::string> sets) {
  ExperimentConfig c = small_config(out, 2);
  c.study = Study::kPreferences;
  c.agents = {"lgl"};
  c.preferences = std::move(sets);
  c.preferences_dir = prefs.string();
  return c;
}

// The message of summarise_dir(dir), "" if it succeeds.
std::string summary_error(const fs::path& dir) {
  try {
    summarise_dir(dir.string());
  } catch (const lgl::InputError& e) {
    return e.what();
  }
  return "";
}

TEST(ExperimentRunner, AnEditedPreferenceFileIsAnotherConfig) {
  const fs::path out = fresh_dir("prefedit");
  const fs::path prefs = fresh_dir("prefedit_files");
  fs::create_directories(prefs);
  std::ofstream(prefs / "mine.pref") << "1 : F on(ego, leftmost)\n";
  ExperimentConfig c = preference_config(out, prefs, {"none", "mine"});
  EXPECT_EQ(run_experiment(c, fake_row).ran, 4);
  std::ofstream(prefs / "mine.pref") << "-1 : F on(ego, leftmost)\n";
  c.episodes = 3;
  const std::string before = slurp(out / "results.jsonl");
  try {
    run_experiment(c, fake_row);
    ADD_FAILURE() << "resumed a file written with another preference text";
  } catch (const lgl::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("preferences"), std::string::npos) << e.what();
  }
  EXPECT_EQ(slurp(out / "results.jsonl"), before);
  fs::remove_all(out);
  fs::remove_all(prefs);
}

// A preference study grows by a new preference set as a table1 run grows by a new agent: the header gains the
// set's text, the rows stay, and a subset of the sets resumes too. Only a set whose text changed is refused,
// and the message names that set alone.
TEST(ExperimentRunner, ANewPreferenceSetExtendsTheFile) {
  const fs::path out = fresh_dir("prefadd");
  const fs::path prefs = fresh_dir("prefadd_files");
  fs::create_directories(prefs);
  std::ofstream(prefs / "left.pref") << "1 : F on(ego, leftmost)\n";
  std::ofstream(prefs / "right.pref") << "1 : F on(ego, rightmost)\n";
  ExperimentConfig c = preference_config(out, prefs, {"none", "left"});
  EXPECT_EQ(run_experiment(c, fake_row).ran, 4);
  const std::string first_text = slurp(out / "results.jsonl");
  const std::string first_rows = first_text.substr(first_text.find('\n') + 1);

  c.preferences = {"none", "left", "right"};
  fs::permissions(out / "results.jsonl", fs::perms::owner_read | fs::perms::owner_write);  // 0600
  const RunReport grown = run_experiment(c, fake_row);
  EXPECT_EQ(fs::status(out / "results.jsonl").permissions() & fs::perms::all,
            fs::perms::owner_read | fs::perms::owner_write);  // the rewritten file keeps its mode
  EXPECT_EQ(grown.ran, 2);
  EXPECT_EQ(grown.skipped, 4);
  const ResultsFile file = read_results((out / "results.jsonl").string());
  EXPECT_EQ(file.header["preferences"]["left"], "1 : F on(ego, leftmost)\n");
  EXPECT_EQ(file.header["preferences"]["right"], "1 : F on(ego, rightmost)\n");
  EXPECT_EQ(file.rows.size(), 6u);
  const std::string text = slurp(out / "results.jsonl");
  EXPECT_EQ(text.substr(text.find('\n') + 1, first_rows.size()), first_rows);  // the old rows, byte for byte

  c.preferences = {"right"};  // a subset: nothing to run, nothing changed
  EXPECT_EQ(run_experiment(c, fake_row).skipped, 2);
  EXPECT_EQ(slurp(out / "results.jsonl"), text);

  std::ofstream(prefs / "right.pref") << "-1 : F on(ego, rightmost)\n";
  c.preferences = {"none", "left", "right"};
  try {
    run_experiment(c, fake_row);
    ADD_FAILURE() << "resumed a file written with another text of 'right'";
  } catch (const lgl::InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("preferences.right = \"1 : F on(ego, rightmost)\\n\" there"), std::string::npos) << m;
    EXPECT_EQ(m.find("leftmost"), std::string::npos) << m;  // the unchanged set is not printed
  }
  EXPECT_EQ(slurp(out / "results.jsonl"), text);

  // and two files of one study with different sets make one summary
  fs::create_directories(out / "mix");
  fs::copy_file(out / "results.jsonl", out / "mix" / "a.jsonl");
  std::ofstream(prefs / "right.pref") << "1 : F on(ego, rightmost)\n";
  ExperimentConfig other = c;
  other.out_dir = (out / "other").string();
  other.preferences = {"right"};
  run_experiment(other, fake_row);
  fs::copy_file(out / "other" / "results.jsonl", out / "mix" / "b.jsonl");
  EXPECT_EQ(summary_error(out / "mix"), "");
  // three files: x.jsonl (sorted first) holds only 'left', y.jsonl and z.jsonl two texts of 'right'
  fs::create_directories(out / "three");
  ExperimentConfig only_left = c;
  only_left.out_dir = (out / "only_left").string();
  only_left.preferences = {"left"};
  run_experiment(only_left, fake_row);
  fs::copy_file(out / "only_left" / "results.jsonl", out / "three" / "x.jsonl");
  fs::copy_file(out / "other" / "results.jsonl", out / "three" / "y.jsonl");
  std::ofstream(prefs / "right.pref") << "-1 : F on(ego, rightmost)\n";
  ExperimentConfig edited = other;
  edited.out_dir = (out / "edited").string();
  edited.first_seed = 300;  // other episodes, so that only the texts differ
  run_experiment(edited, fake_row);
  fs::copy_file(out / "edited" / "results.jsonl", out / "three" / "z.jsonl");
  const std::string m3 = summary_error(out / "three");  // the first file holds no 'right': checked all the same
  EXPECT_NE(m3.find("z.jsonl: preferences.right = \"-1 : F on(ego, rightmost)\\n\", but "), std::string::npos) << m3;
  EXPECT_NE(m3.find("y.jsonl has"), std::string::npos) << m3;
  fs::remove_all(out);
  fs::remove_all(prefs);
}

// The InputError message of run_experiment(c, fake_row), "" if it runs.
std::string run_error(const ExperimentConfig& c) {
  try {
    run_experiment(c, fake_row);
  } catch (const lgl::InputError& e) {
    return e.what();
  }
  return "";
}

// The DQN model is part of the header, but a run without the dqn agent on a file without DQN rows does not
// depend on it: resuming with another --dqn-model is not refused (it was). With DQN rows it still is.
TEST(ExperimentRunner, TheDqnModelMattersOnlyWhereDqnRowsAre) {
  const fs::path out = fresh_dir("dqn_model");
  ExperimentConfig c = small_config(out, 2);  // lgl, idm-mobil
  EXPECT_EQ(run_experiment(c, fake_row).ran, 4);
  ExperimentConfig d = c;
  d.dqn_model = "other.pt";
  d.episodes = 3;
  const RunReport r = run_experiment(d, fake_row);
  EXPECT_EQ(r.ran, 2);
  EXPECT_EQ(r.skipped, 4);
  ExperimentConfig e = d;
  e.agents = {"lgl", "dqn"};
  e.dqn_model = "third.pt";
  const std::string refused = "written by another config (dqn_model";
  EXPECT_NE(run_error(e).find(refused), std::string::npos) << run_error(e);  // a dqn run on another model's file
  // a file with DQN rows: another model is refused even for a run without the dqn agent
  const fs::path out2 = fresh_dir("dqn_model_rows");
  ExperimentConfig f = small_config(out2, 1);
  f.agents = {"dqn"};
  f.dqn_model = "first.pt";
  EXPECT_EQ(run_experiment(f, fake_row).ran, 1);
  ExperimentConfig g = f;
  g.agents = {"lgl"};
  g.dqn_model = "second.pt";
  EXPECT_NE(run_error(g).find(refused), std::string::npos) << run_error(g);
  fs::remove_all(out);
  fs::remove_all(out2);
}

// The horizon, time budget and w3 change no Lattice or IDM+MOBIL row: a file without LGL rows resumes
// under another horizon, as long as no LGL rows are in it or to come.
TEST(ExperimentRunner, TheLglKeysMatterOnlyWhereLglRowsAre) {
  const fs::path out = fresh_dir("lgl_keys");
  ExperimentConfig c = small_config(out, 1);
  c.agents = {"idm-mobil"};
  EXPECT_EQ(run_experiment(c, fake_row).ran, 1);
  ExperimentConfig d = c;
  d.horizon = 12;
  d.w3 = 1.0;
  d.episodes = 2;
  EXPECT_EQ(run_experiment(d, fake_row).ran, 1);
  ExperimentConfig e = d;
  e.agents = {"idm-mobil", "lgl"};  // LGL rows to come: the file's horizon is not this one
  EXPECT_NE(run_error(e).find("written by another config (horizon = 8 there, 12 now)"), std::string::npos)
      << run_error(e);
  e.horizon = c.horizon;
  e.w3 = c.w3;
  EXPECT_EQ(run_experiment(e, fake_row).ran, 2);
  ExperimentConfig f = d;  // LGL rows in the file now: refused even for an idm-mobil run
  EXPECT_NE(run_error(f).find("written by another config (horizon"), std::string::npos) << run_error(f);
  fs::remove_all(out);
}

TEST(ExperimentRunner, SecondWriterOfOneResultsFileIsRefused) {
  const fs::path out = fresh_dir("lock");
  ExperimentConfig c = small_config(out, 3);
  bool inner_refused = false;
  EXPECT_EQ(run_experiment(c,
                           [&](const EpisodeSpec& s) {
                             if (s.agent == "lgl" && s.seed == 101) {
                               // as if the running experiment were in the middle of writing a row: the refused
                               // run must leave that torn tail alone (it used to cut it before checking the lock)
                               const fs::path file = out / "results.jsonl";
                               const std::uintmax_t size = fs::file_size(file);
                               std::ofstream(file, std::ios::app) << R"({"agent":"lg)";
                               try {
                                 run_experiment(c, fake_row);
                               } catch (const lgl::InputError& e) {
                                 inner_refused = std::string(e.what()).find("another lgl experiment") != std::string::npos;
                               }
                               EXPECT_EQ(fs::file_size(file), size + 12);
                               fs::resize_file(file, size);
                             }
                             return fake_row(s);
                           })
                .ran,
            6);
  EXPECT_TRUE(inner_refused);
  EXPECT_EQ(complete_rows(out / "results.jsonl"), 6);
  fs::remove_all(out);
}

TEST(ExperimentSummaryDir, FilesOfDifferentEpisodeLengthsAreNotMerged) {
  const fs::path out = fresh_dir("mixed");
  ExperimentConfig c = small_config(out, 2);
  run_experiment(c, fake_row);
  ExperimentConfig d = c;
  d.duration = 5.0;
  d.out_dir = (out / "other").string();
  run_experiment(d, fake_row);
  fs::copy_file(out / "other" / "results.jsonl", out / "dqn.jsonl");
  EXPECT_THROW(summarise_dir(out.string()), lgl::InputError);
  fs::remove_all(out);
}

TEST(ExperimentSummaryDir, FilesOfAnotherHorizonOrWithOtherRowsOfOneEpisodeAreNotMerged) {
  const fs::path out = fresh_dir("mixed_h");
  ExperimentConfig c = small_config(out, 2);
  c.out_dir = (out / "a").string();
  run_experiment(c, fake_row);
  ExperimentConfig d = c;
  d.horizon = 2;
  d.out_dir = (out / "b").string();
  run_experiment(d, fake_row);
  fs::create_directories(out / "mix");
  fs::copy_file(out / "a" / "results.jsonl", out / "mix" / "a.jsonl");
  fs::copy_file(out / "b" / "results.jsonl", out / "mix" / "b.jsonl");
  // found whatever the file names: the summary used to take the rows of the file that sorted first
  EXPECT_NE(summary_error(out / "mix").find("horizon = 2"), std::string::npos) << summary_error(out / "mix");

  // the same config, the same episodes with other figures (e.g. another build): refused, naming the episode
  ExperimentConfig e = c;
  e.out_dir = (out / "c").string();
  run_experiment(e, [](const EpisodeSpec& s) {
    EpisodeRow r = fake_row(s);
    if (s.seed == 101) r.mean_speed += 1.0;
    return r;
  });
  fs::create_directories(out / "dup");
  fs::copy_file(out / "a" / "results.jsonl", out / "dup" / "a.jsonl");
  fs::copy_file(out / "c" / "results.jsonl", out / "dup" / "c.jsonl");
  const std::string m = summary_error(out / "dup");
  EXPECT_NE(m.find("seed 101 differs"), std::string::npos) << m;
  // the same episodes run again (other wall times only) are fine
  fs::remove(out / "dup" / "c.jsonl");
  ExperimentConfig again = c;
  again.out_dir = (out / "again").string();
  run_experiment(again, [](const EpisodeSpec& s) {
    EpisodeRow r = fake_row(s);
    r.wall_time = 7.5;
    return r;
  });
  fs::copy_file(out / "again" / "results.jsonl", out / "dup" / "again.jsonl");
  EXPECT_EQ(summary_error(out / "dup"), "");
  fs::remove_all(out);
}

}  // namespace

// A stop request ends the run between episodes; an episode that fails after it (Ctrl-C also reaches lgl-dqn,
// which runs the DQN episodes) counts as the interruption, not as an error.
TEST(ExperimentRunner, AStopRequestEndsTheRunBetweenEpisodes) {
  const fs::path out = fresh_dir("stop");
  ExperimentConfig c = small_config(out, 5);  // 10 episodes
  bool stop = false;
  int calls = 0;
  const RunReport r = run_experiment(
      c,
      [&](const EpisodeSpec& s) {
        if (++calls == 3) {
          stop = true;  // the signal arrives during the third episode, which it kills
          throw std::runtime_error("lgl-dqn: killed by signal 2");
        }
        return fake_row(s);
      },
      {}, [&] { return stop; });
  EXPECT_TRUE(r.interrupted);
  EXPECT_EQ(r.ran, 2);
  EXPECT_EQ(complete_rows(out / "results.jsonl"), 2);
  stop = false;  // resumed: the other 8 run
  const RunReport again = run_experiment(c, fake_row, {}, [&] { return stop; });
  EXPECT_FALSE(again.interrupted);
  EXPECT_EQ(again.ran, 8);
  EXPECT_EQ(again.skipped, 2);
  // without a stop request the same failure is an error
  const fs::path out2 = fresh_dir("stop2");
  c.out_dir = out2.string();
  EXPECT_THROW(run_experiment(c, [](const EpisodeSpec&) -> EpisodeRow { throw std::runtime_error("boom"); }, {},
                              [] { return false; }),
               std::runtime_error);
  fs::remove_all(out);
  fs::remove_all(out2);
}

// The header records the lgl that started the file, to trace a file to its code; it is not compared, so a file
// of another build, or one from before the key, is still read, resumed and merged.
TEST(ExperimentRunner, TheHeaderNamesTheLglThatWroteItAndOlderFilesResume) {
  const fs::path out = fresh_dir("version");
  const ExperimentConfig c = small_config(out, 2);
  ASSERT_EQ(run_experiment(c, fake_row).ran, 4);
  const fs::path file = out / "results.jsonl";
  const ResultsFile now = read_results(file.string());
  EXPECT_EQ(now.header.value("lgl_version", ""), lgl::version_text());
  for (const nlohmann::json& version : {nlohmann::json(), nlohmann::json("0.0.1 (commit 0123456789ab)")}) {
    nlohmann::json header = now.header;
    if (version.is_null()) header.erase("lgl_version");
    else header["lgl_version"] = version;
    std::string text = slurp(file);
    text = nlohmann::json{{"header", header}}.dump() + text.substr(text.find('\n'));
    std::ofstream(file, std::ios::trunc) << text;
    ExperimentConfig more = c;
    more.episodes = 3;
    const RunReport report = run_experiment(more, fake_row);
    EXPECT_EQ(report.skipped, 4) << version;
    EXPECT_EQ(report.ran, 2) << version;
    EXPECT_EQ(read_results(file.string()).header.value("lgl_version", nlohmann::json()), version);  // kept as it was
    // truncate to the first four rows again for the next case
    std::string again = slurp(file);
    std::size_t at = 0;
    for (int line = 0; line < 5; ++line) at = again.find('\n', at) + 1;
    std::ofstream(file, std::ios::trunc) << again.substr(0, at);
  }
  // a file without the key is merged with one that has it (results.jsonl has the other build's now)
  std::ofstream(out / "old.jsonl") << R"({"header":{"study":"table1","row_format":3,"duration":2.0,"horizon":8,)"
                                   << R"("time_budget":0.0,"w3":0.0,"dqn_model":"models/dqn_density{density}.pt"}})" << "\n";
  EXPECT_NO_THROW((void)summarise_dir(out.string()));
  fs::remove_all(out);
}

// The model placeholder takes the density as it reads back exactly: 0.25 took the model of 0.2 ("{:.1f}"),
// and another density's model would have run silently. 1.0 and 0.5 keep the shipped models' names.
TEST(ExperimentConfigCheck, TheDqnModelOfADensityIsItsOwn) {
  const fs::path dir = fresh_dir("dqn_names");
  fs::create_directories(dir);
  for (const char* m : {"model_0.2.pt", "model_1.0.pt", "model_0.5.pt"}) std::ofstream(dir / m) << "x";
  ExperimentConfig c;
  c.agents = {"dqn"};
  c.dqn_binary = "/bin/true";  // executable; it fails the later check for --row-json
  c.dqn_model = (dir / "model_{density}.pt").string();
  auto message = [&](std::vector<double> densities) -> std::string {
    c.densities = std::move(densities);
    try {
      (void)make_episode_fn(c);
    } catch (const lgl::InputError& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_NE(message({0.25}).find("no model file '" + (dir / "model_0.25.pt").string() + "' for density 0.25"),
            std::string::npos) << message({0.25});
  EXPECT_NE(message({1.0, 0.5}).find("has no 'run --row-json'"), std::string::npos) << message({1.0, 0.5});
  EXPECT_EQ(std::ifstream(LGL_DATA_DIR "/../models/dqn_density1.0.pt").good(), true);  // the names shipped
  EXPECT_EQ(std::ifstream(LGL_DATA_DIR "/../models/dqn_density0.5.pt").good(), true);
  fs::remove_all(dir);
}

// Fields are named where their values came from (FieldNames): the flag or the file's key, not a bare key.
TEST(ExperimentConfigCheck, MessagesNameTheSourceOfAValue) {
  ExperimentConfig c;
  c.episodes = 0;
  c.jobs = 0;
  auto message = [&](const FieldNames& names) -> std::string {
    try {
      validate(c, names);
    } catch (const lgl::InputError& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_EQ(message({}), "episodes: must be in 1..1000000, got 0");
  EXPECT_EQ(message({{"episodes", "--episodes"}}), "--episodes: must be in 1..1000000, got 0");
  c.episodes = 1;
  EXPECT_EQ(message({{"jobs", "x.yaml: jobs"}}), "x.yaml: jobs: must be in 1..64, got 0");
  c.jobs = 1;
  c.horizon = 0;
  EXPECT_EQ(message({{"horizon", "--horizon"}}).rfind("--horizon: must be in 1..", 0), 0u) << message({});
  // load_config reports the keys its file set
  const fs::path dir = fresh_dir("names");
  fs::create_directories(dir);
  std::ofstream(dir / "c.yaml") << "episodes: 3\nfirst_seed: 9\n";
  FieldNames names;
  (void)load_config((dir / "c.yaml").string(), ExperimentConfig{}, &names);
  EXPECT_EQ(names, (FieldNames{{"episodes", (dir / "c.yaml").string() + ": episodes"},
                               {"first_seed", (dir / "c.yaml").string() + ": first_seed"}}));
  // With `names` the ranges are the caller's, checked once its flags apply: a flag replaces a bad file value,
  // and a bad value that stays is named with its file and key.
  std::ofstream(dir / "j.yaml") << "jobs: 0\nepisodes: 600000\n";
  FieldNames j_names;
  ExperimentConfig j = load_config((dir / "j.yaml").string(), ExperimentConfig{}, &j_names);
  EXPECT_EQ(j.jobs, 0);
  const auto validate_message = [&] {
    try {
      validate(j, j_names);
    } catch (const lgl::InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(validate_message(), (dir / "j.yaml").string() + ": jobs: must be in 1..64, got 0");
  j.jobs = 1;
  j_names["jobs"] = "--jobs";
  EXPECT_EQ(validate_message(), (dir / "j.yaml").string() + ": episodes: 600000 per group times 6 groups (agents x "
                                "densities) is more than 1000000 episodes");
  j.agents = {"idm-mobil"};  // the flags' smaller plan
  j.densities = {1.0};
  EXPECT_EQ(validate_message(), "");
  // without `names` (no flags to come) load_config checks the file's values itself
  EXPECT_THROW((void)load_config((dir / "j.yaml").string(), ExperimentConfig{}), lgl::InputError);
  fs::remove_all(dir);
}

// A run refused because results.jsonl cannot be appended to changes nothing, byte for byte: it used to give the
// file a new header first (a rename, which the folder allows) when a new preference set joined, and to cut a
// torn last row with fs::resize_file, whose failure was an "internal error" (filesystem_error) instead of the
// input error naming the file. The refused runs are made by a user whom the file's mode binds (as root, a
// child that has become nobody: lgl::test::in_unprivileged_child).
TEST(ExperimentRunner, ARefusedRunChangesNothing) {
  const fs::path out = fresh_dir("refused");
  const fs::path prefs = fresh_dir("refused_files");
  fs::create_directories(prefs);
  std::ofstream(prefs / "left.pref") << "1 : F on(ego, leftmost)\n";
  std::ofstream(prefs / "right.pref") << "1 : F on(ego, rightmost)\n";
  ExperimentConfig c = preference_config(out, prefs, {"none", "left"});
  EXPECT_EQ(run_experiment(c, fake_row).ran, 4);
  const fs::path file = out / "results.jsonl";
  std::ofstream(file, std::ios::app) << R"({"agent":"lg)";  // a torn last row
  fs::permissions(file, fs::perms::owner_read | fs::perms::group_read | fs::perms::others_read);  // 0444
  // The folder is the child's (a rename into it, the header's rewrite, is allowed); the file is not writable.
  if (::geteuid() == 0) {
    for (const fs::path& dir : {out, prefs}) {
      ASSERT_EQ(::chown(dir.c_str(), 65534, 65534), 0) << dir;
      for (const fs::directory_entry& e : fs::directory_iterator(dir))  // e.g. the lock file
        if (e.path() != file) {
          ASSERT_EQ(::chown(e.path().c_str(), 65534, 65534), 0) << e.path();
        }
    }
  }
  const std::string before = slurp(file);
  for (const std::vector<std::string>& sets : {std::vector<std::string>{"none", "left"},  // cut the torn row
                                               std::vector<std::string>{"none", "left", "right"}}) {  // new header
    c.preferences = sets;
    c.episodes = 3;
    const std::string failed = lgl::test::in_unprivileged_child([&]() -> std::string {
      int calls = 0;
      try {
        run_experiment(c, [&](const EpisodeSpec& s) {
          ++calls;
          return fake_row(s);
        });
        return "appended to a read-only file";
      } catch (const lgl::InputError& e) {
        if (std::string(e.what()) != file.string() + ": cannot append: Permission denied")
          return std::string("message: ") + e.what();
      }
      return calls == 0 ? "" : "episodes ran";
    });
    EXPECT_EQ(failed, "") << sets.size() << " sets";
    EXPECT_EQ(slurp(file), before) << sets.size() << " sets";
    EXPECT_EQ(fs::status(file).permissions() & fs::perms::all,
              fs::perms::owner_read | fs::perms::group_read | fs::perms::others_read);
  }
  // Writable again, the same run cuts the torn row, joins the new set's text and runs what is missing.
  fs::permissions(file, fs::perms::owner_read | fs::perms::owner_write);
  EXPECT_EQ(run_experiment(c, fake_row).ran, 5);
  EXPECT_EQ(complete_rows(file), 9);
  fs::remove_all(out);
  fs::remove_all(prefs);
}

// An entry of the results folder whose kind cannot be read (a symbolic link loop named *.jsonl) is an input
// error naming it, in `summary DIR` and before a run's first change and episode (the summary at a run's end
// read the folder after every episode had run); it was a filesystem_error, an "internal error". A dangling
// link and a folder named *.jsonl are still skipped.
TEST(ExperimentSummaryDir, ASymlinkLoopIsAnInputErrorNamingIt) {
  const fs::path out = fresh_dir("symlink_loop");
  ExperimentConfig c = small_config(out, 1);
  EXPECT_EQ(run_experiment(c, fake_row).ran, 2);
  fs::create_symlink("nowhere.jsonl", out / "dangling.jsonl");
  fs::create_directories(out / "folder.jsonl");
  EXPECT_EQ(summary_error(out), "");
  fs::create_symlink("loop.jsonl", out / "loop.jsonl");
  const std::string expected = (out / "loop.jsonl").string() + ": cannot read: Too many levels of symbolic links";
  EXPECT_EQ(summary_error(out), expected);
  const std::string before = slurp(out / "results.jsonl");
  c.episodes = 2;
  int calls = 0;
  try {
    run_experiment(c, [&](const EpisodeSpec& s) {
      ++calls;
      return fake_row(s);
    });
    ADD_FAILURE() << "ran with a results folder that cannot be summarised";
  } catch (const lgl::InputError& e) {
    EXPECT_EQ(std::string(e.what()), expected);
  }
  EXPECT_EQ(calls, 0);
  EXPECT_EQ(slurp(out / "results.jsonl"), before);
  fs::remove_all(out);
}

// A header of the wrong shape is an input error naming the file, its line and the key, checked before the header
// is copied or compared: `"preferences": 5` failed in a merge with "bad JSON: type_error ..." naming neither, and
// a value nested 300000 deep overflowed the stack in nlohmann's recursive copy (SIGSEGV).
TEST(ExperimentRunner, AHeaderOfTheWrongShapeIsNamedWithItsFileAndKey) {
  const fs::path out = fresh_dir("header_shape");
  const ExperimentConfig c = small_config(out, 1);
  EXPECT_EQ(run_experiment(c, fake_row).ran, 2);
  const fs::path file = out / "results.jsonl";
  const std::string good = slurp(file);
  const std::string rows = good.substr(good.find('\n') + 1);
  const std::string deep = std::string(300000, '[') + std::string(300000, ']');
  const std::string head = R"({"header":{"study":"table1","row_format":3,"duration":2.0,)";
  const std::string where = file.string() + ":1: header: ";
  for (const auto& [value, message] : std::vector<std::pair<std::string, std::string>>{
           {R"("preferences":5)", "preferences: expected an object of preference texts, got number"},
           {R"("preferences":["pf1"])", "preferences: expected an object of preference texts, got array"},
           {R"("preferences":{"pf1":3})", "preferences.pf1: expected a string (the file's text), got number"},
           {R"("preferences":{"pf1":)" + deep + "}", "preferences.pf1: expected a string (the file's text), got array"},
           {R"("note":)" + deep, "note: expected a number, string, true/false or null, got array"},
           {R"("horizon":{"h":8})", "horizon: expected a number, string, true/false or null, got object"}}) {
    const std::string text = head + value + "}}\n" + rows;
    std::ofstream(file, std::ios::trunc | std::ios::binary) << text;
    try {
      (void)read_results(file.string());
      ADD_FAILURE() << "read the header " << value.substr(0, 40);
    } catch (const lgl::InputError& e) {
      EXPECT_EQ(std::string(e.what()), where + message);
    }
    EXPECT_EQ(summary_error(out), where + message);
    EXPECT_THROW(run_experiment(c, fake_row), lgl::InputError);
    EXPECT_EQ(slurp(file), text) << "a refused run changed the file";
  }
  fs::remove_all(out);
}
