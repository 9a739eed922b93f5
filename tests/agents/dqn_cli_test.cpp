#include <gtest/gtest.h>

#include <sys/wait.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "lgl/experiment/experiment.hpp"
#include "lgl/util/command.hpp"

// `lgl run --agent dqn` hands over to the lgl-dqn program next to lgl (built only with libtorch).
TEST(Cli, RunAgentDqnExecsLglDqnAndPrintsMetrics) {
  namespace fs = std::filesystem;
  const fs::path dqn = fs::path(LGL_CLI).parent_path() / "lgl-dqn";
  if (!fs::exists(dqn)) GTEST_SKIP() << dqn << " not built (LGL_WITH_TORCH=OFF)";
  const fs::path model = fs::path(LGL_DATA_DIR).parent_path() / "models" / "dqn_density1.0.pt";
  ASSERT_TRUE(fs::exists(model)) << model;
  const std::string cmd = std::string(LGL_CLI) + " run --agent dqn --model " + model.string() +
                          " --density 1.0 --seed 1 --episodes 1 2>&1";
  const auto [out, status] = lgl::run_command(cmd);
  EXPECT_EQ(status, 0) << out;
  EXPECT_NE(out.find("mean speed"), std::string::npos) << out;
  EXPECT_NE(out.find("agent dqn"), std::string::npos) << out;
}

// Without lgl-dqn (or with it), options meant for lgl-dqn are refused for the other agents.
TEST(Cli, RunRejectsDqnOnlyOptionsForOtherAgents) {
  const std::string extra = std::string(LGL_CLI) + " run --agent idm-mobil --traffic idm > /dev/null 2>&1";
  EXPECT_EQ(WEXITSTATUS(std::system(extra.c_str())), 2);
  const std::string model = std::string(LGL_CLI) + " run --agent idm-mobil --model x.pt > /dev/null 2>&1";
  EXPECT_EQ(WEXITSTATUS(std::system(model.c_str())), 2);
}

// `lgl-dqn run --row-json` (what `lgl experiment` reads): one JSON line that is a complete result row.
TEST(Cli, LglDqnRowJsonIsACompleteExperimentRow) {
  namespace fs = std::filesystem;
  const fs::path dqn = fs::path(LGL_CLI).parent_path() / "lgl-dqn";
  if (!fs::exists(dqn)) GTEST_SKIP() << dqn << " not built (LGL_WITH_TORCH=OFF)";
  const fs::path model = fs::path(LGL_DATA_DIR).parent_path() / "models" / "dqn_density1.0.pt";
  ASSERT_TRUE(fs::exists(model)) << model;
  const std::string cmd = dqn.string() + " run --agent dqn --model " + model.string() +
                          " --env paper --density 1.0 --duration 8 --seed 3 --episodes 1 --row-json";
  const auto [out, status] = lgl::run_command(cmd);
  ASSERT_EQ(status, 0) << out;
  ASSERT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << out;  // the row and nothing else
  const lgl::experiment::EpisodeRow r = lgl::experiment::row_from_json(nlohmann::json::parse(out), "lgl-dqn");
  EXPECT_EQ(r.agent, "dqn");
  EXPECT_EQ(r.seed, 3u);
  EXPECT_EQ(r.density, 1.0);
  EXPECT_GT(r.frames, 0);
  EXPECT_NEAR(r.sim_time, r.crashed ? r.sim_time : 8.0, 1e-9);
  EXPECT_EQ(r.lane_changes_left + r.lane_changes_right, r.lane_changes);
  ASSERT_EQ(r.lane_time_share.size(), 4u);
  double share = 0.0, mean_lane = 0.0;
  for (std::size_t l = 0; l < 4; ++l) {
    share += r.lane_time_share[l];
    mean_lane += static_cast<double>(l) * r.lane_time_share[l];
  }
  EXPECT_NEAR(share, 1.0, 1e-9);
  EXPECT_NEAR(r.mean_lane, mean_lane, 1e-9);
  // --row-json is for one episode of the trained Q network (the experiment refuses other agents' rows)
  const std::string two = dqn.string() + " run --agent dqn --model " + model.string() + " --episodes 2 --row-json > /dev/null 2>&1";
  EXPECT_EQ(WEXITSTATUS(std::system(two.c_str())), 2);
  const std::string random = dqn.string() + " run --agent random --row-json > /dev/null 2>&1";
  EXPECT_EQ(WEXITSTATUS(std::system(random.c_str())), 2);
  const std::string untrained = dqn.string() + " run --agent dqn-untrained --row-json > /dev/null 2>&1";
  EXPECT_EQ(WEXITSTATUS(std::system(untrained.c_str())), 2);
}
