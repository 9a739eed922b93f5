// lgl reason's JSON input (reason_input_from_json): options that the given input form does not use are errors.
#include <gtest/gtest.h>

#include <string>

#include <nlohmann/json.hpp>

#include "lgl/reasoning/reason_json.hpp"
#include "lgl/util/error.hpp"

namespace {

std::string input_error(const std::string& text) {
  try {
    (void)lgl::reasoning::reason_input_from_json(nlohmann::json::parse(text));
  } catch (const lgl::InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

// `rss` and `selection` only turn `cars` into a snapshot; beside a `snapshot` they were silently ignored.
TEST(ReasonJson, RssAndSelectionAreOnlyForCars) {
  const std::string snapshot = R"("snapshot": {"lanes": {"ego": 0}, "dist": []})";
  EXPECT_EQ(input_error(R"({"lanes": 2, )" + snapshot + R"(, "rss": {"rho": 5}})"),
            "rss: only with 'cars' (a 'snapshot' gives its distance classes itself)");
  EXPECT_EQ(input_error(R"({"lanes": 2, )" + snapshot + R"(, "selection": {"front_range": 0}})"),
            "selection: only with 'cars' (a 'snapshot' gives its distance classes itself)");
  EXPECT_EQ(input_error(R"({"lanes": 2, )" + snapshot + "}"), "");
  const std::string cars = R"("cars": [{"id": "ego", "lane": 0, "s": 0, "v": 20}])";
  EXPECT_EQ(input_error(R"({"lanes": 2, )" + cars + R"(, "rss": {"rho": 5}, "selection": {"front_range": 0}})"), "");
}
