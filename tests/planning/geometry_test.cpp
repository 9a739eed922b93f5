#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "lgl/planning/geometry.hpp"

using namespace lgl::planning;

TEST(Geometry, TouchingAxisAlignedBoxesOverlap) {
  // 5 m long boxes with centres 5 m apart share an edge: contact counts (HighwayEnv semantics).
  EXPECT_TRUE(boxes_overlap({0, 0, 0, 5, 2}, {5, 0, 0, 5, 2}));
  EXPECT_TRUE(boxes_overlap({0, 0, 0, 5, 2}, {0, 2, 0, 5, 2}));  // side by side, touching
  EXPECT_FALSE(boxes_overlap({0, 0, 0, 5, 2}, {5.001, 0, 0, 5, 2}));
  EXPECT_FALSE(boxes_overlap({0, 0, 0, 5, 2}, {0, 2.001, 0, 5, 2}));
}

TEST(Geometry, ApartAndOverlapping) {
  EXPECT_FALSE(boxes_overlap({0, 0, 0, 5, 2}, {100, 0, 0, 5, 2}));
  EXPECT_FALSE(boxes_overlap({0, 0, 0, 5, 2}, {0, 4, 0, 5, 2}));  // neighbouring lane centres
  EXPECT_TRUE(boxes_overlap({0, 0, 0, 5, 2}, {1, 0.5, 0.3, 5, 2}));
  EXPECT_TRUE(boxes_overlap({0, 0, 0, 5, 2}, {0, 0, 0, 1, 1}));  // containment
}

TEST(Geometry, RotatedBoxCornerContact) {
  // A square of side 2 rotated by 45 deg has its corner sqrt(2) from its centre along x. Put it so
  // that the corner lies exactly at / just beyond the right edge (x = 2.5) of an axis-aligned box.
  const double r = std::sqrt(2.0);
  EXPECT_TRUE(boxes_overlap({0, 0, 0, 5, 2}, {2.5 + r - 1e-9, 0, M_PI / 4, 2, 2}));
  EXPECT_FALSE(boxes_overlap({0, 0, 0, 5, 2}, {2.5 + r + 1e-6, 0, M_PI / 4, 2, 2}));
  // Two parallel 45-degree boxes side by side: their axis-aligned bounding boxes overlap, the boxes
  // do not (3.11 m apart across their width axis, half-widths 0.5 + 0.5).
  const OrientedBox a{0, 0, M_PI / 4, 4, 1};
  const OrientedBox b{2.2, -2.2, M_PI / 4, 4, 1};
  EXPECT_FALSE(boxes_overlap(a, b));
}

TEST(Geometry, AgreesWithPointSamplingOracle) {
  // Oracle: two convex boxes intersect iff some sample point lies in both (dense grid on box a).
  auto inside = [](const OrientedBox& b, double x, double y) {
    const double c = std::cos(b.heading), s = std::sin(b.heading);
    const double dx = x - b.cx, dy = y - b.cy;
    return std::abs(c * dx + s * dy) <= b.length / 2 && std::abs(-s * dx + c * dy) <= b.width / 2;
  };
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> pos(-6, 6), ang(-M_PI, M_PI);
  int agree = 0, total = 0;
  for (int i = 0; i < 400; ++i) {
    const OrientedBox a{0, 0, ang(rng), 5, 2};
    const OrientedBox b{pos(rng), pos(rng), ang(rng), 5, 2};
    bool sampled = false;
    const double c = std::cos(a.heading), s = std::sin(a.heading);
    for (int u = 0; u <= 100 && !sampled; ++u)
      for (int v = 0; v <= 40 && !sampled; ++v) {
        const double lx = -2.5 + 5.0 * u / 100, ly = -1.0 + 2.0 * v / 40;
        sampled = inside(b, c * lx - s * ly, s * lx + c * ly);
      }
    const bool sat = boxes_overlap(a, b);
    // Sampling can miss slivers thinner than the grid, never report a false overlap.
    if (sampled) {
      EXPECT_TRUE(sat);
    }
    agree += (sampled == sat);
    ++total;
  }
  EXPECT_GE(agree, total * 97 / 100);
}
