#include <gtest/gtest.h>

#include "lgl/htsl/model.hpp"

using namespace lgl::htsl;

TEST(Rss, EqualSpeeds25WithDefaults) {
  // 25*0.1 + 0.5*5*0.01 + 25.5^2/10 - 25^2/10 = 2.5 + 0.025 + 65.025 - 62.5 = 5.05
  EXPECT_NEAR(rss_distance(25.0, 25.0, RssParams{}), 5.05, 1e-12);
}
