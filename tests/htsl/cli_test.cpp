#include <gtest/gtest.h>

#include <sys/wait.h>

#include <algorithm>
#include <cstdlib>
#include <unistd.h>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "../common/files.hpp"
#include "lgl/htsl/parser.hpp"

namespace fs = std::filesystem;
using namespace lgl::htsl;

namespace {

struct CliResult {
  int code = -1;
  std::string out, err;
};

using lgl::test::slurp;

class FormulaCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("lgl_formula_cli_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  CliResult run(const std::string& args) {
    const fs::path out = dir_ / "out.txt", err = dir_ / "err.txt";
    const std::string cmd = std::string("'") + LGL_CLI + "' " + args + " >'" + out.string() + "' 2>'" + err.string() + "'";
    const int status = std::system(cmd.c_str());
    CliResult r;
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = slurp(out);
    r.err = slurp(err);
    return r;
  }

  fs::path write(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    std::ofstream(p) << text;
    return p;
  }

  fs::path dir_;
};

std::string data(const std::string& rel) { return std::string(LGL_DATA_DIR) + "/" + rel; }

const char* kScenario = R"({
  "lanes": 3, "cars": ["ego", "c"],
  "states": [
    {"lanes": {"ego": 1, "c": 1}, "dist": [["c", "ego", 2]]},
    {"lanes": {"ego": 2, "c": 1}, "dist": [["c", "ego", 2]]},
    {"lanes": {"ego": 2, "c": 1}, "dist": [["c", "ego", 1]]},
    {"lanes": {"ego": 2, "c": 1}, "dist": [["c", "ego", 0]]}
  ],
  "actions": [{"ego": "cut_right"}, {"ego": "dec_dist"}, {"ego": "dec_dist"}]
})";

}  // namespace

TEST_F(FormulaCli, CheckGoalPrintsNormalisedForm) {
  const CliResult r = run("formula check '" + data("goals/overtake_all.htsl") + "'");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out, "F forall c: c != ego -> exists d: dist(c, ego, d) & d <= 0\n");
}

TEST_F(FormulaCli, CheckPreferenceFilesPrintsOneNormalisedEntryPerLine) {
  for (const char* name : {"paper.pref", "pf1.pref", "pf2.pref", "pf3.pref", "pf4.pref", "pf5.pref"}) {
    const std::string path = data(std::string("preferences/") + name);
    const CliResult r = run("formula check '" + path + "'");
    ASSERT_EQ(r.code, 0) << name << ": " << r.err;
    const std::vector<Preference> file = parse_preferences(slurp(path), path);
    const std::vector<Preference> printed = parse_preferences(r.out, "stdout");
    ASSERT_EQ(printed.size(), file.size()) << name;
    EXPECT_EQ(static_cast<std::size_t>(std::count(r.out.begin(), r.out.end(), '\n')), file.size()) << name;
    for (std::size_t i = 0; i < file.size(); ++i) {
      EXPECT_EQ(printed[i].utility, file[i].utility);
      EXPECT_TRUE(equal(*printed[i].formula, *file[i].formula)) << name << " entry " << i;
    }
  }
  const CliResult r = run("formula check '" + data("preferences/pf3.pref") + "'");
  EXPECT_EQ(r.out, "1 : F G on(ego, rightmost)\n");
}

TEST_F(FormulaCli, CheckFromStdin) {
  const fs::path p = write("in.htsl", "G(on(ego,0)|on(ego,1))");
  const CliResult r = run("formula check - <'" + p.string() + "'");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out, "G (on(ego, 0) | on(ego, 1))\n");
}

TEST_F(FormulaCli, CheckMalformedFileExits2WithPosition) {
  const fs::path bad = write("bad.htsl", "# a goal\nF forall c: c != ego ->\n  (exists d: dist(c, ego, d) & d <= )\n");
  const CliResult r = run("formula check '" + bad.string() + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.out, "");
  EXPECT_NE(r.err.find(bad.string() + ":3:37: unexpected ')', expected a term"), std::string::npos) << r.err;

  const fs::path badpref = write("bad.pref", "# prefs\n-1 : F on(ego, 0)\n2 : G on(ego, lane7)\n");
  const CliResult p = run("formula check '" + badpref.string() + "'");
  EXPECT_EQ(p.code, 2);
  EXPECT_NE(p.err.find(badpref.string() + ":3:15:"), std::string::npos) << p.err;

  const CliResult missing = run("formula check '" + (dir_ / "nope.htsl").string() + "'");
  EXPECT_EQ(missing.code, 2);
  EXPECT_NE(missing.err.find("nope.htsl"), std::string::npos) << missing.err;
}

TEST_F(FormulaCli, EvalPrintsTrueOrFalse) {
  const fs::path sc = write("s.json", kScenario);
  const std::string base = "formula eval --scenario '" + sc.string() + "' ";
  CliResult r = run(base + "'F dist(c, ego, 0)'");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out, "true\n");
  r = run(base + "'dist(c, ego, 0)'");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out, "false\n");
  r = run(base + "--step 3 'dist(c, ego, 0) & !X true'");
  EXPECT_EQ(r.out, "true\n");
  r = run(base + "\"$(cat '" + data("preferences/pf1.pref") + "' | grep -v '^#' | sed 's/^-1 ://')\"");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out, "true\n");
}

TEST_F(FormulaCli, EvalBadInputExits2) {
  const fs::path sc = write("s.json", kScenario);
  const std::string base = "formula eval --scenario '" + sc.string() + "' ";
  CliResult r = run(base + "'on(ego, '");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("<formula>:1:8:"), std::string::npos) << r.err;
  r = run(base + "'on(c9, 1)'");  // both inputs are named
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("<formula> on " + sc.string() + ": formula names car 'c9'"), std::string::npos) << r.err;
  r = run(base + "--step 9 'true'");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find(sc.string() + ": step 9 is beyond the scenario's last step 3"), std::string::npos) << r.err;
  const fs::path broken = write("broken.json", "{\"lanes\": 3, \"cars\": [\"ego\"], \"states\": [{\"lanes\": {\"ego\": 5}, \"dist\": []}]}");
  r = run("formula eval --scenario '" + broken.string() + "' true");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("states[0].lanes.ego: lane 5 outside 0..2"), std::string::npos) << r.err;
  const fs::path notjson = write("x.json", "{ nope");
  r = run("formula eval --scenario '" + notjson.string() + "' true");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("x.json"), std::string::npos) << r.err;
  const fs::path overflow = write("big.json", "{\"lanes\": 1e999, \"cars\": [\"ego\"], \"states\": []}");
  r = run("formula eval --scenario '" + overflow.string() + "' true");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("big.json: bad JSON"), std::string::npos) << r.err;
}
