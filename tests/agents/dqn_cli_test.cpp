#include <gtest/gtest.h>

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

// `lgl run --agent dqn` hands over to the lgl-dqn program next to lgl (built only with libtorch).
TEST(Cli, RunAgentDqnExecsLglDqnAndPrintsMetrics) {
  namespace fs = std::filesystem;
  const fs::path dqn = fs::path(LGL_CLI).parent_path() / "lgl-dqn";
  if (!fs::exists(dqn)) GTEST_SKIP() << dqn << " not built (LGL_WITH_TORCH=OFF)";
  const fs::path model = fs::path(LGL_DATA_DIR).parent_path() / "models" / "dqn_density1.0.pt";
  ASSERT_TRUE(fs::exists(model)) << model;
  const std::string cmd = std::string(LGL_CLI) + " run --agent dqn --model " + model.string() +
                          " --density 1.0 --seed 1 --episodes 1 2>&1";
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(::popen(cmd.c_str(), "r"), ::pclose);
  ASSERT_TRUE(pipe);
  std::string out;
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), buf.size(), pipe.get())) out += buf.data();
  const int status = ::pclose(pipe.release());
  ASSERT_TRUE(WIFEXITED(status)) << out;
  EXPECT_EQ(WEXITSTATUS(status), 0) << out;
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
