// Summary arithmetic (against hand-computed values), table layout and summary.json.
#include <gtest/gtest.h>

#include <cmath>
#include <algorithm>
#include <filesystem>
#include <unistd.h>
#include <sys/wait.h>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "lgl/experiment/experiment.hpp"
#include "lgl/util/error.hpp"

namespace fs = std::filesystem;
using namespace lgl::experiment;

namespace {

EpisodeRow row(const std::string& agent, double density, std::uint64_t seed, double speed, std::optional<double> ttc,
               bool success, int overtakes_right, std::vector<double> share) {
  EpisodeRow r;
  r.agent = agent;
  r.density = density;
  r.seed = seed;
  r.mean_speed = speed;
  r.min_ttc_front = ttc;
  r.success = success;
  r.crashed = !success;
  r.overtakes_right = overtakes_right;
  r.pull_out_overtakes_right = overtakes_right / 2;  // a share of them, for the pull-out column
  r.lane_time_share = std::move(share);
  r.sandwiched_time = 0.5 * static_cast<double>(seed);
  return r;
}

}  // namespace

TEST(ExperimentSummary, StatIsMeanSampleSdAndMedianOfFiniteValues) {
  const double inf = std::numeric_limits<double>::infinity();
  const Stat s = stat_of({20.0, 22.0, inf, 27.0, NAN});
  EXPECT_EQ(s.n, 3);
  EXPECT_DOUBLE_EQ(s.mean, 23.0);
  // ((20-23)^2 + (22-23)^2 + (27-23)^2) / (3 - 1) = 26 / 2 = 13
  EXPECT_DOUBLE_EQ(s.sd, std::sqrt(13.0));
  EXPECT_DOUBLE_EQ(s.median, 22.0);
  const Stat even = stat_of({4.0, 1.0, 3.0, 2.0});
  EXPECT_DOUBLE_EQ(even.median, 2.5);
  EXPECT_DOUBLE_EQ(even.sd, std::sqrt(5.0 / 3.0));  // squares 2.25 + 0.25 + 0.25 + 2.25 = 5
  const Stat one = stat_of({7.0});
  EXPECT_EQ(one.n, 1);
  EXPECT_DOUBLE_EQ(one.mean, 7.0);
  EXPECT_DOUBLE_EQ(one.sd, 0.0);
  EXPECT_EQ(stat_of({}).n, 0);
}

TEST(ExperimentSummary, GroupsGiveTableOneColumns) {
  const std::vector<EpisodeRow> rows{
      row("idm-mobil", 1.0, 1, 21.0, 10.0, true, 0, {0.0, 0.0, 0.0, 1.0}),
      row("lgl", 1.0, 1, 20.0, 1.0, true, 1, {0.5, 0.5, 0.0, 0.0}),
      row("lgl", 1.0, 2, 22.0, std::nullopt, true, 0, {0.0, 0.0, 0.25, 0.75}),
      row("lgl", 1.0, 3, 27.0, 3.0, false, 2, {1.0, 0.0, 0.0, 0.0}),
      row("lgl", 1.0, 3, 99.0, 99.0, true, 9, {1.0, 0.0, 0.0, 0.0}),  // duplicate key: ignored
      row("lgl", 0.5, 1, 28.0, 4.0, true, 0, {0.0, 1.0, 0.0, 0.0}),
  };
  const std::vector<GroupSummary> g = summarise(rows);
  ASSERT_EQ(g.size(), 3u);
  // Density descending, then lgl before idm-mobil.
  EXPECT_EQ(g[0].agent, "lgl");
  EXPECT_DOUBLE_EQ(g[0].density, 1.0);
  EXPECT_EQ(g[1].agent, "idm-mobil");
  EXPECT_DOUBLE_EQ(g[2].density, 0.5);

  const GroupSummary& lgl = g[0];
  EXPECT_EQ(lgl.episodes, 3);
  EXPECT_DOUBLE_EQ(lgl.speed.mean, 23.0);
  EXPECT_DOUBLE_EQ(lgl.speed.sd, std::sqrt(13.0));
  EXPECT_EQ(lgl.min_ttc.n, 2);  // the episode that never closed on a leader has no finite TTC
  EXPECT_DOUBLE_EQ(lgl.min_ttc.mean, 2.0);
  EXPECT_DOUBLE_EQ(lgl.min_ttc.sd, std::sqrt(2.0));
  EXPECT_DOUBLE_EQ(lgl.success_pct, 200.0 / 3.0);
  EXPECT_EQ(lgl.crashes, 1);
  EXPECT_DOUBLE_EQ(lgl.overtakes_right.mean, 1.0);
  EXPECT_DOUBLE_EQ(lgl.overtakes_right.sd, 1.0);
  EXPECT_DOUBLE_EQ(lgl.pull_out_overtakes_right.mean, 1.0 / 3.0);  // (0 + 0 + 1) / 3
  EXPECT_EQ(lgl.pull_out_overtakes_left.mean, 0.0);
  EXPECT_DOUBLE_EQ(lgl.rightmost_share.mean, 0.25);  // (0 + 0.75 + 0) / 3
  EXPECT_DOUBLE_EQ(lgl.leftmost_share.mean, 0.5);    // (0.5 + 0 + 1) / 3
  EXPECT_DOUBLE_EQ(lgl.sandwiched_time.mean, 1.0);   // (0.5 + 1.0 + 1.5) / 3
  EXPECT_EQ(lgl.lane_changes_left.n, 0);             // -1 = not measured: left out

  const std::string md = table1_markdown(g);
  EXPECT_NE(md.find("| High (1.0) | LGL+Lattice | 23.00 (3.61) | 2.00 (1.41) | 66.7 | 3 | 2 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| High (1.0) | IDM+MOBIL | 21.00 (–) | 10.00 (–) | 100.0 | 1 |"), std::string::npos) << md;
  EXPECT_LT(md.find("High (1.0) | LGL"), md.find("Low (0.5) | LGL"));
  EXPECT_EQ(preferences_markdown(g), "");  // no preference rows
}

TEST(ExperimentSummary, PreferenceTableListsEachPreferenceInOrder) {
  std::vector<EpisodeRow> rows;
  for (const char* p : {"pf2", "none", "pf10", "pf1"}) {
    EpisodeRow r = row("lgl", 1.0, 1, 25.0, 2.0, true, 0, {0.0, 0.0, 0.0, 1.0});
    r.preference = p;
    rows.push_back(r);
  }
  const std::vector<GroupSummary> g = summarise(rows);
  ASSERT_EQ(g.size(), 4u);
  EXPECT_EQ(g[0].preference, "none");
  EXPECT_EQ(g[1].preference, "pf1");
  EXPECT_EQ(g[2].preference, "pf2");
  EXPECT_EQ(g[3].preference, "pf10");
  const std::string md = preferences_markdown(g);
  EXPECT_NE(md.find("| High (1.0) | pf1 | 1 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| pull-outs right (Pf1) | pull-outs left (Pf2) |"), std::string::npos) << md;
  EXPECT_NE(md.find("1.00 (–)"), std::string::npos) << md;  // rightmost share of 1
  // Table I shows only the preference-free group.
  const std::string t1 = table1_markdown(g);
  EXPECT_EQ(std::count(t1.begin(), t1.end(), '\n'), 3);
}

TEST(ExperimentSummary, SummariseDirMergesResultFilesAndWritesJson) {
  const fs::path dir = fs::temp_directory_path() / ("lgl_exp_summary_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  EXPECT_THROW(summarise_dir(dir.string()), lgl::InputError);  // missing directory
  fs::create_directories(dir);
  EXPECT_THROW(summarise_dir(dir.string()), lgl::InputError);  // no results file
  auto write = [&](const std::string& name, const std::vector<EpisodeRow>& rows) {
    std::ofstream f(dir / name);
    f << R"({"header":{"study":"table1","row_format":3,"duration":60.0}})" << "\n";
    for (const EpisodeRow& r : rows) f << to_json(r).dump() << "\n";
  };
  write("results.jsonl", {row("lgl", 1.0, 1, 20.0, 1.0, true, 0, {1, 0, 0, 0}),
                          row("lgl", 1.0, 2, 24.0, 3.0, true, 0, {1, 0, 0, 0})});
  write("dqn.jsonl", {row("dqn", 1.0, 1, 28.0, 0.5, false, 0, {})});
  const std::string md = summarise_dir(dir.string());
  EXPECT_NE(md.find("| High (1.0) | LGL+Lattice | 22.00 (2.83) | 2.00 (1.41) | 100.0 | 2 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| High (1.0) | RL (DQN) | 28.00 (–) | 0.50 (–) | 0.0 | 1 |"), std::string::npos) << md;
  std::ifstream f(dir / "summary.json");
  const nlohmann::json j = nlohmann::json::parse(f);
  ASSERT_EQ(j["groups"].size(), 2u);
  EXPECT_EQ(j["groups"][0]["agent"], "lgl");
  EXPECT_DOUBLE_EQ(j["groups"][0]["ave_speed"]["mean"].get<double>(), 22.0);
  EXPECT_DOUBLE_EQ(j["groups"][0]["ave_speed"]["sd"].get<double>(), std::sqrt(8.0));
  EXPECT_TRUE(j["groups"][1]["ave_speed"]["sd"].is_null());  // n = 1
  EXPECT_TRUE(j["groups"][1]["rightmost_lane_share"]["mean"].is_null());  // not measured
  EXPECT_FALSE(fs::exists(dir / "summary.json.tmp"));
  // Not summarised as if measured: a foreign header, or a row no episode can have (named by file and line).
  auto message = [&] {
    try {
      (void)summarise_dir(dir.string());
    } catch (const lgl::InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  std::ofstream(dir / "dqn.jsonl") << R"({"header":{"study":"foo","row_format":3,"duration":60.0}})" << "\n";
  EXPECT_NE(message().find("dqn.jsonl:1: header"), std::string::npos) << message();
  std::ofstream(dir / "dqn.jsonl") << R"({"header":{"study":"table1","duration":60.0}})" << "\n";
  EXPECT_NE(message().find("row_format"), std::string::npos) << message();
  EpisodeRow odd = row("dqn", 1.0, 1, 28.0, 0.5, false, 0, {});
  odd.density = -1.0;
  write("dqn.jsonl", {odd});
  EXPECT_NE(message().find("dqn.jsonl:2: field 'density': must be > 0"), std::string::npos) << message();
  EpisodeRow more_pull_outs = row("dqn", 1.0, 1, 28.0, 0.5, false, 1, {});
  more_pull_outs.pull_out_overtakes_right = 2;  // a pull-out is an overtake too
  write("dqn.jsonl", {more_pull_outs});
  EXPECT_NE(message().find("dqn.jsonl:2: field 'pull_out_overtakes_right': must be in 0..overtakes_right"), std::string::npos)
      << message();
  nlohmann::json wrapped = to_json(row("dqn", 1.0, 1, 28.0, 0.5, false, 0, {}));
  wrapped["frames"] = 4294967297LL;  // get<int>() would read 1
  std::ofstream(dir / "dqn.jsonl") << R"({"header":{"study":"table1","row_format":3,"duration":60.0}})" << "\n"
                                   << wrapped.dump() << "\n";
  EXPECT_NE(message().find("field 'frames': integer out of range"), std::string::npos) << message();
  fs::remove_all(dir);
}

// A preference study without the "none" baseline has no Table I row: no table at all (it printed the header and
// the |---| line with nothing under them), in summarise_dir too.
TEST(ExperimentSummary, NoTableOneWithoutItsRows) {
  EpisodeRow r = row("lgl", 1.0, 1, 25.0, 2.0, true, 0, {0.0, 0.0, 0.0, 1.0});
  r.preference = "pf3";
  const std::vector<GroupSummary> g = summarise({r});
  EXPECT_EQ(table1_markdown(g), "");
  EXPECT_NE(preferences_markdown(g), "");
  const fs::path dir = fs::temp_directory_path() / ("lgl_exp_summary_pf_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "results.jsonl") << R"({"header":{"study":"preferences","row_format":3,"duration":60.0}})"
                                       << "\n" << to_json(r).dump() << "\n";
  const std::string md = summarise_dir(dir.string());
  EXPECT_EQ(md.find("Method"), std::string::npos) << md;
  EXPECT_EQ(md.rfind("| Dens. | Pref. |", 0), 0u) << md;
  fs::remove_all(dir);
}
