// Checks that warmed-up LatticePlanner::plan and trajectory_collides calls do not allocate (global operator new counted).
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <random>
#include <span>
#include <vector>

#include "lgl/planning/lattice.hpp"

namespace {
std::atomic<long> g_allocations{0};
std::atomic<bool> g_counting{false};
}  // namespace

void* operator new(std::size_t n) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

using namespace lgl::planning;

TEST(LatticeAllocation, WarmCallsDoNotAllocate) {
  const RoadGeometry road{4, 4.0};
  LatticePlanner planner({}, road);
  const DefaultRegion def(DefaultRegionParams{road});
  SltvBoxParams gp;
  gp.l_band = {4.0, 8.0};
  gp.s_interval = [](double t, double) { return Interval{0.0, 40.0 + 20.0 * t}; };
  gp.velocity_keeping_sample = true;  // as LGL's guidance_region
  const SltvBoxRegion guided(gp);
  std::vector<Obstacle> obs;
  std::mt19937_64 rng(1);
  for (int i = 0; i < 10; ++i)
    obs.push_back(Obstacle{20.0 + 15.0 * i, 4.0 * (i % 4), 0.0,
                           std::uniform_real_distribution<double>(15, 30)(rng), 5.0, 2.0});
  const CartesianState ego{0.0, 4.0, 0.0, 25.0, 0.0, 0.0};
  // A validator that judges every collision-free candidate and accepts none but every tenth call: the path where
  // the planner runs through its sorted candidates (LGL's R0 check on the way; review 31).
  struct EveryTenth final : TrajectoryValidator {
    mutable int calls = 0;
    bool valid(std::span<const TrajectoryPoint> points) const override { return !points.empty() && ++calls % 10 == 0; }
  } every_tenth;
  PlanRequest validated{ego, &guided, obs, nullptr, 0.1};
  validated.validator = &every_tenth;
  Trajectory out, prev;
  // Warm-up: buffers (and `out`) grow to their working size.
  ASSERT_TRUE(planner.plan({ego, &def, obs, nullptr, 0.0}, prev).ok());
  ASSERT_TRUE(planner.plan({ego, &def, obs, &prev, 0.1}, out).ok());
  (void)planner.plan({ego, &guided, obs, &prev, 0.1}, out);
  validated.previous = &prev;
  (void)planner.plan(validated, out);
  g_allocations = 0;
  g_counting = true;
  for (int k = 0; k < 20; ++k) {
    (void)planner.plan({ego, &def, obs, &prev, 0.1}, out);
    (void)planner.plan({ego, &guided, obs, &prev, 0.1}, out);
    (void)planner.trajectory_collides(prev, obs);  // as LGL checks a kept trajectory
    (void)planner.plan(validated, out);
  }
  EXPECT_GT(every_tenth.calls, 20);
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0);
  // The counter itself works: a cold planner call allocates.
  g_counting = true;
  LatticePlanner cold({}, road);
  Trajectory fresh;
  (void)cold.plan({ego, &def, obs, nullptr, 0.0}, fresh);
  g_counting = false;
  EXPECT_GT(g_allocations.load(), 0);
}
