// Lattice planning latency (p50/p99 over random 10-car scenes) for the default and a guidance-like region.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "lgl/htsl/model.hpp"
#include "lgl/planning/lattice.hpp"

using namespace lgl::planning;

namespace {

const RoadGeometry kRoad{4, 4.0};

struct BenchScene {
  CartesianState ego;
  std::vector<Obstacle> obstacles;
};

// 10 cars on 4 lanes from 60 m behind to 160 m ahead of the ego (HighwayEnv density ~1 looks like
// this around the ego), speeds 15-30 m/s, no overlap with the ego or each other.
std::vector<BenchScene> make_scenes(int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int> lane(0, 3);
  std::uniform_real_distribution<double> x(-60.0, 160.0), v(15.0, 30.0), ev(20.0, 30.0);
  std::vector<BenchScene> scenes;
  for (int i = 0; i < n; ++i) {
    BenchScene s;
    s.ego = CartesianState{0.0, 4.0, 0.0, ev(rng), 0.0, 0.0};
    while (s.obstacles.size() < 10) {
      Obstacle o{x(rng), 4.0 * lane(rng), 0.0, v(rng), 5.0, 2.0};
      bool clash = std::abs(o.y - 4.0) < 0.1 && std::abs(o.x) < 15.0;
      for (const auto& q : s.obstacles) clash = clash || (std::abs(q.y - o.y) < 0.1 && std::abs(q.x - o.x) < 8.0);
      if (!clash) s.obstacles.push_back(o);
    }
    scenes.push_back(std::move(s));
  }
  return scenes;
}

// A guidance-like region: the ego's lane, behind the nearest car ahead in that lane by 5 m plus the
// RSS distance (the authors' D = 2 class; htsl::rss_distance with the default RssParams), 4 x 4
// (t, v) grid and 7 s-samples per cell.
SltvBoxRegion guidance_region(const BenchScene& s) {
  double lead_x = std::numeric_limits<double>::infinity(), lead_v = 0.0;
  for (const auto& o : s.obstacles)
    if (std::abs(o.y - s.ego.y) < 0.1 && o.x > s.ego.x && o.x < lead_x) lead_x = o.x, lead_v = o.speed;
  SltvBoxParams p;
  p.l_band = {4.0, 8.0};
  p.min_s_length = 2.0;
  const double lead_s = lead_x;  // s = x on the highway reference line
  p.s_interval = [lead_s, lead_v](double t, double v) {
    if (!std::isfinite(lead_s)) return Interval{};
    const double gap = 5.0 + lgl::htsl::rss_distance(lead_v, v, lgl::htsl::RssParams{});
    return Interval{-std::numeric_limits<double>::infinity(), lead_s + lead_v * t - gap};
  };
  return SltvBoxRegion(p);
}

// Thread CPU time [us]: unlike wall time it does not count preemption by other processes on a
// shared machine (the percentiles of both are reported).
double thread_cpu_us() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e6 + ts.tv_nsec * 1e-3;
}

void report(benchmark::State& state, std::vector<double>& wall, std::vector<double>& cpu, int ok,
            int calls) {
  auto pct = [](std::vector<double>& v, double q) {
    std::sort(v.begin(), v.end());
    return v[static_cast<std::size_t>(q * (v.size() - 1))];
  };
  state.counters["cpu_p50_us"] = pct(cpu, 0.50);
  state.counters["cpu_p99_us"] = pct(cpu, 0.99);
  state.counters["wall_p50_us"] = pct(wall, 0.50);
  state.counters["wall_p99_us"] = pct(wall, 0.99);
  state.counters["ok_frac"] = static_cast<double>(ok) / calls;
}

void run(benchmark::State& state, bool guided) {
  const auto scenes = make_scenes(64, 2024);
  std::vector<SltvBoxRegion> guided_regions;
  for (const auto& s : scenes) guided_regions.push_back(guidance_region(s));
  const DefaultRegion def(DefaultRegionParams{kRoad});
  LatticePlanner planner({}, kRoad);
  Trajectory out;
  std::vector<double> wall, cpu;
  wall.reserve(1 << 20);
  cpu.reserve(1 << 20);
  int ok = 0, calls = 0;
  std::size_t i = 0;
  for (auto _ : state) {
    const std::size_t k = i++ % scenes.size();
    const SamplingRegion* region = guided ? static_cast<const SamplingRegion*>(&guided_regions[k]) : &def;
    const double c0 = thread_cpu_us();
    const auto t0 = std::chrono::steady_clock::now();
    const PlanResult r = planner.plan({scenes[k].ego, region, scenes[k].obstacles, nullptr, 0.0}, out);
    const auto t1 = std::chrono::steady_clock::now();
    const double c1 = thread_cpu_us();
    benchmark::DoNotOptimize(out.points.data());
    ok += r.ok();
    ++calls;
    if (wall.size() < wall.capacity()) {
      wall.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
      cpu.push_back(c1 - c0);
    }
  }
  report(state, wall, cpu, ok, calls);
}

void BM_LatticeDefaultRegion(benchmark::State& state) { run(state, false); }
void BM_LatticeGuidanceRegion(benchmark::State& state) { run(state, true); }

}  // namespace

BENCHMARK(BM_LatticeDefaultRegion)->Unit(benchmark::kMicrosecond)->MinTime(2.0);
BENCHMARK(BM_LatticeGuidanceRegion)->Unit(benchmark::kMicrosecond)->MinTime(2.0);
BENCHMARK_MAIN();
