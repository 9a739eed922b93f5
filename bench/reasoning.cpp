// Latency of one reasoning + evaluation call on 500 seeded random realistic scenes (ego + up to 8 cars,
// 4 lanes, H = 12, default goal), without preferences and with Pf1..Pf5 together.
// Reports p50/p95/p99 wall latency [ms] per call as counters (and the share of calls that time out with
// the default 20 ms budget in the *_budget variants). Run:
//   build-reason/bench/lgl_bench_reasoning --benchmark_repetitions=1
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdlib>
#include <ctime>
#include <chrono>
#include <fstream>
#include <random>
#include <sstream>
#include <vector>

#include <fmt/format.h>

#include "lgl/evaluation/evaluator.hpp"
#include "lgl/htsl/model.hpp"
#include "lgl/htsl/parser.hpp"
#include "lgl/reasoning/reasoner.hpp"

namespace {

std::vector<lgl::htsl::Scenario> scenes(int count, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<lgl::htsl::Scenario> out;
  const int lanes = 4;
  std::uniform_int_distribution<int> lane_d(0, lanes - 1), count_d(0, 8);
  std::uniform_real_distribution<double> s_d(-30.0, 150.0), v_d(18.0, 32.0), ev_d(22.0, 30.0);
  while (static_cast<int>(out.size()) < count) {
    std::vector<lgl::htsl::Car> cars{{"ego", lane_d(rng), 0.0, ev_d(rng), 5.0}};
    const int n = count_d(rng);
    for (int i = 0; i < 3 * n; ++i) {
      lgl::htsl::Car c{fmt::format("v{}", i), lane_d(rng), s_d(rng), v_d(rng), 5.0};
      bool overlap = false;  // realistic: no two cars overlap on one lane
      for (const auto& o : cars) overlap = overlap || (o.lane == c.lane && std::abs(o.s - c.s) < 8.0);
      if (!overlap) cars.push_back(c);
    }
    auto sel = lgl::htsl::select_cars(cars, lanes);
    if (static_cast<int>(sel.size()) > n + 1) sel.resize(n + 1);
    out.push_back(lgl::htsl::make_snapshot(sel, lanes, lgl::htsl::RssParams{}));
  }
  return out;
}

std::vector<lgl::htsl::Preference> all_prefs() {
  std::vector<lgl::htsl::Preference> out;
  for (int k = 1; k <= 5; ++k) {
    const std::string path = std::string(LGL_DATA_DIR) + "/preferences/pf" + std::to_string(k) + ".pref";
    std::ifstream in(path);
    std::ostringstream ss;
    ss << in.rdbuf();
    for (auto& p : lgl::htsl::parse_preferences(ss.str(), path)) out.push_back(p);
  }
  return out;
}

// CPU time of the calling thread [ms]: clingo solves synchronously in it, so this is the call's own cost,
// robust against other jobs on a shared machine (wall latency is reported too).
double thread_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) * 1e-6;
}

double pct(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  const std::size_t i = std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())));
  return v[i];
}

void run(benchmark::State& state, bool prefs, double budget) {
  const char* env = std::getenv("LGL_BENCH_SCENES");  // fewer scenes for quick profiling
  const auto sc = scenes(env ? std::atoi(env) : 500, 20261213);
  const auto pf = prefs ? all_prefs() : std::vector<lgl::htsl::Preference>{};
  lgl::reasoning::ReasoningParams params;
  params.time_budget = budget;
  lgl::reasoning::Reasoner reasoner(params);
  std::vector<double> lat, cpu;
  long timeouts = 0, goals = 0;
  double ground = 0, solve = 0, models = 0, cands = 0;
  for (auto _ : state) {
    for (const auto& s : sc) {
      lgl::reasoning::ReasoningProblem p;
      p.snapshot = s;
      p.preferences = pf;
      const auto t0 = std::chrono::steady_clock::now();
      const double c0 = thread_cpu_ms();
      auto res = reasoner.solve(p);
      res.selected = lgl::evaluation::select_best(res.candidates, lgl::evaluation::evaluation_params(params));
      lat.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
      cpu.push_back(thread_cpu_ms() - c0);
      benchmark::DoNotOptimize(res.selected);
      timeouts += res.status == lgl::reasoning::ReasoningStatus::kTimeout;
      goals += res.status == lgl::reasoning::ReasoningStatus::kGoal;
      ground += res.stats.ground_ms;
      solve += res.stats.solve_ms;
      models += static_cast<double>(res.stats.models);
      cands += static_cast<double>(res.candidates.size());
    }
  }
  state.counters["p50_ms"] = pct(lat, 0.50);
  state.counters["p95_ms"] = pct(lat, 0.95);
  state.counters["p99_ms"] = pct(lat, 0.99);
  state.counters["max_ms"] = pct(lat, 1.0);
  state.counters["cpu_p50_ms"] = pct(cpu, 0.50);
  state.counters["cpu_p95_ms"] = pct(cpu, 0.95);
  state.counters["cpu_p99_ms"] = pct(cpu, 0.99);
  state.counters["mean_ground_ms"] = ground / static_cast<double>(lat.size());
  state.counters["mean_solve_ms"] = solve / static_cast<double>(lat.size());
  state.counters["mean_models"] = models / static_cast<double>(lat.size());
  state.counters["mean_candidates"] = cands / static_cast<double>(lat.size());
  state.counters["timeout_share"] = static_cast<double>(timeouts) / static_cast<double>(lat.size());
  state.counters["goal_share"] = static_cast<double>(goals) / static_cast<double>(lat.size());
}

void BM_Reason_NoPrefs(benchmark::State& s) { run(s, false, 0.0); }
void BM_Reason_Pf1to5(benchmark::State& s) { run(s, true, 0.0); }
void BM_Reason_NoPrefs_Budget20ms(benchmark::State& s) { run(s, false, 0.020); }
void BM_Reason_Pf1to5_Budget20ms(benchmark::State& s) { run(s, true, 0.020); }

BENCHMARK(BM_Reason_NoPrefs)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Reason_Pf1to5)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Reason_NoPrefs_Budget20ms)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Reason_Pf1to5_Budget20ms)->Iterations(1)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
