#include "lgl/util/data_dir.hpp"

#include <filesystem>

#include <gtest/gtest.h>

#include "../common/files.hpp"

// In a build tree the data are the source tree's (the tests' own LGL_DATA_DIR), with the preference library.
TEST(DataDir, ABuildTreeReadsTheSourceTreesData) {
  EXPECT_EQ(lgl::data_dir(), LGL_DATA_DIR);
  EXPECT_TRUE(std::filesystem::is_regular_file(lgl::data_dir() + "/preferences/pf1.pref"));
}

// Without the source tree (an install on another machine) the installed copy is read.
TEST(DataDir, TheInstalledCopyWhenTheSourceTreeIsGone) {
  const std::filesystem::path dir = lgl::test::fresh_dir("lgl_data_dir_test", "");
  EXPECT_EQ(lgl::pick_data_dir((dir / "gone").string(), "/opt/share/lgl"), "/opt/share/lgl");
  EXPECT_EQ(lgl::pick_data_dir(dir.string(), "/opt/share/lgl"), dir.string());
  std::filesystem::remove_all(dir);
}
