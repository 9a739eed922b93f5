// Steady-state latency of one reasoning + evaluation call, as a closed loop sees it, on 500 seeded random
// realistic scenes (ego + up to 8 cars, 4 lanes, H = 12, default goal), without preferences and with
// Pf1..Pf5 together, each without a budget and with the default 20 ms budget (*_Budget20ms), with the
// default fixed search order, and with Pf1..Pf5 also in the solver's own order (*_SolverOrder).
// Before timing, Reasoner::prepare() is called for every scene, so every problem shape (here: one per car
// count) is grounded once up front, as a closed loop does at start-up; the timed calls then pay no
// grounding. Counters:
//   p50/p95/p99/max_ms          wall latency per call [ms]; cpu_p50/p95/p99_ms thread CPU time per call [ms]
//   mean_ground_ms (timed calls, expected 0), mean_solve_ms, mean_models, mean_candidates
//   conflicts_p50 / conflicts_p99  clasp conflicts per call; conflicts_total over all 500 calls (cache hits add
//     none; deterministic for a given commit, unlike the times, so it compares encodings across commits)
//   timeout_share, goal_share, cache_hit_share (share of timed calls answered from the result cache: the
//     scenes are kept as generated, and small ones repeat, e.g. the ego alone on one of 4 lanes),
//   early_stop_share (share of the goal calls that were not cache hits whose search stopped once every
//     one-step successor was found, stats.early_stop)
//   miss_p50_ms / miss_p95_ms   wall latency of the calls that were not cache hits [ms]
//   one_step_share, proof_share  shares of the solve time spent in the one-step solve and, in the goal solve,
//     after its last model (proving that nothing better exists); tail_*: the same over the 5 % of the calls
//     (cache hits included) with the longest solve_ms
//   shapes                      distinct problem shapes (groundings) among the scenes
//   cold_ground_mean_ms / cold_ground_max_ms  wall time of the prepare() calls that grounded (first of
//     their shape) [ms]: the one-off cold cost
// BM_CompileProgram / BM_PrepareKnownShape (arg 1: with Pf1..Pf5): what a call pays to find its shape,
// compiling the ASP text against the compile-input key of a kept shape [us per scene].
// Build and run (Release, one core):
//   cmake -S . -B build-rtest -G Ninja -DCMAKE_BUILD_TYPE=Release -DLGL_WITH_TORCH=OFF
//   cmake --build build-rtest -j2 --target lgl_bench_reasoning
//   taskset -c 0 build-rtest/bench/lgl_bench_reasoning --benchmark_counters_tabular=true
// (LGL_BENCH_SCENES=N uses the first N scenes only, for quick profiling. LGL_BENCH_CALLS_CSV=PREFIX writes
// one row per call to PREFIX<benchmark>.csv: scene, cars, CPU ms, the stats' split, conflicts, models,
// candidates, longest candidate length; which scenes are slow and where their time goes.)
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdlib>
#include <ctime>
#include <chrono>
#include <fstream>
#include <numeric>
#include <random>
#include <set>
#include <string>
#include <sstream>
#include <vector>

#include <fmt/format.h>

#include "lgl/evaluation/evaluator.hpp"
#include "lgl/htsl/model.hpp"
#include "lgl/htsl/parser.hpp"
#include "lgl/reasoning/asp_program.hpp"
#include "lgl/reasoning/reasoner.hpp"
#include "lgl/util/clock.hpp"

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

// The preferences of a variant: none, Pf1..Pf5 together, or Pf<k> alone (k = 1..5: a user picks one, as in
// the paper's preference study).
constexpr int kAllPrefs = -1;
std::vector<lgl::htsl::Preference> prefs_of(int which) {
  if (which == 0) return {};
  auto all = all_prefs();
  if (which == kAllPrefs) return all;
  return {all.at(static_cast<std::size_t>(which - 1))};
}

void run(benchmark::State& state, int which_prefs, double budget, const char* name, bool fixed_order = true) {
  const char* env = std::getenv("LGL_BENCH_SCENES");  // fewer scenes for quick profiling
  const auto sc = scenes(env ? std::atoi(env) : 500, 20261213);
  const auto pf = prefs_of(which_prefs);
  lgl::reasoning::ReasoningParams params;
  params.time_budget = budget;
  params.fixed_witness_order = fixed_order;
  lgl::reasoning::Reasoner reasoner(params);
  std::vector<lgl::reasoning::ReasoningProblem> problems;
  for (const auto& s : sc) {
    lgl::reasoning::ReasoningProblem p;
    p.snapshot = s;
    p.preferences = pf;
    problems.push_back(std::move(p));
  }
  // Cold start, untimed: ground every shape. A prepare() grounds iff its shape is new (the shape key is the
  // S0-independent program text; there are fewer shapes than the reasoner keeps, so none is evicted).
  std::set<std::string> shapes;
  std::vector<double> cold;
  for (const auto& p : problems) {
    const bool is_new = shapes
                            .insert(lgl::reasoning::compile_program(p, *lgl::reasoning::overtake_all_goal(),
                                                                    params.horizon, fixed_order)
                                        .shape_key())
                            .second;
    const auto t0 = std::chrono::steady_clock::now();
    reasoner.prepare(p);
    if (is_new) cold.push_back(lgl::ms_since(t0));
  }
  std::vector<double> lat, cpu, miss, conflicts;
  struct Split {
    double solve, one_step, proof;
  };
  std::vector<Split> splits;  // per call, for the shares
  long timeouts = 0, goals = 0, hits = 0, goal_misses = 0, early_stops = 0;
  double ground = 0, solve = 0, models = 0, cands = 0;
  std::ofstream calls_csv;
  if (const char* prefix = std::getenv("LGL_BENCH_CALLS_CSV")) {
    calls_csv.open(std::string(prefix) + name + ".csv");
    calls_csv << "scene,cars,cpu_ms,solve_ms,one_step_ms,goal_solve_ms,last_model_ms,conflicts,models,candidates,max_length,cache_hit\n";
  }
  for (auto _ : state) {
    for (const auto& p : problems) {
      const auto t0 = std::chrono::steady_clock::now();
      const double c0 = thread_cpu_ms();
      auto res = reasoner.solve(p);
      res.selected = lgl::evaluation::select_best(res.candidates, lgl::evaluation::evaluation_params(params));
      lat.push_back(lgl::ms_since(t0));
      cpu.push_back(thread_cpu_ms() - c0);
      benchmark::DoNotOptimize(res.selected);
      timeouts += res.status == lgl::reasoning::ReasoningStatus::kTimeout;
      goals += res.status == lgl::reasoning::ReasoningStatus::kGoal;
      hits += res.stats.cache_hit;
      if (res.status == lgl::reasoning::ReasoningStatus::kGoal && !res.stats.cache_hit) {
        ++goal_misses;
        early_stops += res.stats.early_stop;
      }
      if (!res.stats.cache_hit) miss.push_back(lat.back());
      ground += res.stats.ground_ms;
      solve += res.stats.solve_ms;
      models += static_cast<double>(res.stats.models);
      conflicts.push_back(static_cast<double>(res.stats.conflicts));
      splits.push_back({res.stats.solve_ms, res.stats.one_step_ms, res.stats.goal_solve_ms - res.stats.last_model_ms});
      if (calls_csv.is_open()) {
        int longest = 0;
        for (const auto& c : res.candidates) longest = std::max(longest, c.length);
        calls_csv << fmt::format("{},{},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{},{},{},{},{}\n", &p - problems.data(),
                                 p.snapshot.cars.size(), cpu.back(), res.stats.solve_ms, res.stats.one_step_ms,
                                 res.stats.goal_solve_ms, res.stats.last_model_ms, res.stats.conflicts,
                                 res.stats.models, res.candidates.size(), longest, res.stats.cache_hit ? 1 : 0);
      }
      cands += static_cast<double>(res.candidates.size());
    }
  }
  const double calls = static_cast<double>(lat.size());
  state.counters["p50_ms"] = pct(lat, 0.50);
  state.counters["p95_ms"] = pct(lat, 0.95);
  state.counters["p99_ms"] = pct(lat, 0.99);
  state.counters["max_ms"] = pct(lat, 1.0);
  state.counters["cpu_p50_ms"] = pct(cpu, 0.50);
  state.counters["cpu_p95_ms"] = pct(cpu, 0.95);
  state.counters["cpu_p99_ms"] = pct(cpu, 0.99);
  state.counters["mean_ground_ms"] = ground / calls;
  state.counters["mean_solve_ms"] = solve / calls;
  state.counters["mean_models"] = models / calls;
  state.counters["mean_candidates"] = cands / calls;
  state.counters["conflicts_p50"] = pct(conflicts, 0.50);  // clasp conflicts per call: how hard the search is
  state.counters["conflicts_p99"] = pct(conflicts, 0.99);
  state.counters["conflicts_total"] = std::accumulate(conflicts.begin(), conflicts.end(), 0.0);
  state.counters["timeout_share"] = static_cast<double>(timeouts) / calls;
  state.counters["goal_share"] = static_cast<double>(goals) / calls;
  state.counters["cache_hit_share"] = static_cast<double>(hits) / calls;
  state.counters["early_stop_share"] = goal_misses == 0 ? 0.0 : static_cast<double>(early_stops) / static_cast<double>(goal_misses);
  state.counters["miss_p50_ms"] = miss.empty() ? 0.0 : pct(miss, 0.50);
  state.counters["miss_p95_ms"] = miss.empty() ? 0.0 : pct(miss, 0.95);
  state.counters["shapes"] = static_cast<double>(shapes.size());
  auto shares = [](const std::vector<Split>& v, double Split::*part) {
    double all = 0, of = 0;
    for (const Split& x : v) {
      all += x.solve;
      of += x.*part;
    }
    return all > 0 ? of / all : 0.0;
  };
  std::vector<Split> tail = splits;
  std::sort(tail.begin(), tail.end(), [](const Split& a, const Split& b) { return a.solve > b.solve; });
  tail.resize(std::max<std::size_t>(1, tail.size() / 20));
  state.counters["one_step_share"] = shares(splits, &Split::one_step);
  state.counters["proof_share"] = shares(splits, &Split::proof);
  state.counters["tail_one_step_share"] = shares(tail, &Split::one_step);
  state.counters["tail_proof_share"] = shares(tail, &Split::proof);
  double cold_sum = 0;
  for (double c : cold) cold_sum += c;
  state.counters["cold_ground_mean_ms"] = cold.empty() ? 0.0 : cold_sum / static_cast<double>(cold.size());
  state.counters["cold_ground_max_ms"] = cold.empty() ? 0.0 : pct(cold, 1.0);
}

void BM_Reason_NoPrefs(benchmark::State& s) { run(s, 0, 0.0, "NoPrefs"); }
void BM_Reason_Pf1to5(benchmark::State& s) { run(s, kAllPrefs, 0.0, "Pf1to5"); }
void BM_Reason_NoPrefs_Budget20ms(benchmark::State& s) { run(s, 0, 0.020, "NoPrefs_Budget20ms"); }
void BM_Reason_Pf1to5_Budget20ms(benchmark::State& s) { run(s, kAllPrefs, 0.020, "Pf1to5_Budget20ms"); }
// One preference at a time (arg k: Pf<k>), as a user of the paper's study chooses one.
void BM_Reason_OnePref(benchmark::State& s) {
  const int k = static_cast<int>(s.range(0));
  run(s, k, 0.0, ("Pf" + std::to_string(k)).c_str());
}
// The solver's own search order with preferences (ReasoningParams::fixed_witness_order false, as the LGL
// agent runs): faster, but the witness may depend on earlier calls.
void BM_Reason_Pf1to5_SolverOrder(benchmark::State& s) { run(s, kAllPrefs, 0.0, "Pf1to5_SolverOrder", false); }

// What a call pays to find its shape: compiling the ASP text (what every call did before the compile-input
// key), against Reasoner::prepare on a shape that is already kept (validation, the key, the lookup), per
// scene, cycling over the 500 scenes; arg 1: with Pf1..Pf5.
std::vector<lgl::reasoning::ReasoningProblem> shape_problems(bool prefs) {
  std::vector<lgl::reasoning::ReasoningProblem> out;
  const auto pf = prefs ? all_prefs() : std::vector<lgl::htsl::Preference>{};
  for (const auto& s : scenes(500, 20261213)) {
    lgl::reasoning::ReasoningProblem p;
    p.snapshot = s;
    p.preferences = pf;
    out.push_back(std::move(p));
  }
  return out;
}

void BM_CompileProgram(benchmark::State& state) {
  const auto problems = shape_problems(state.range(0) != 0);
  const auto goal = lgl::reasoning::overtake_all_goal();
  std::size_t i = 0;
  for (auto _ : state) {
    const auto prog = lgl::reasoning::compile_program(problems[i++ % problems.size()], *goal, 12);
    benchmark::DoNotOptimize(prog.shape_key());
  }
}

void BM_PrepareKnownShape(benchmark::State& state) {
  const auto problems = shape_problems(state.range(0) != 0);
  lgl::reasoning::Reasoner reasoner;
  for (const auto& p : problems) reasoner.prepare(p);  // every shape grounded (9: fewer than kept)
  std::size_t i = 0;
  for (auto _ : state) reasoner.prepare(problems[i++ % problems.size()]);
}

BENCHMARK(BM_CompileProgram)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PrepareKnownShape)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Reason_NoPrefs)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Reason_Pf1to5)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Reason_NoPrefs_Budget20ms)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Reason_Pf1to5_Budget20ms)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Reason_Pf1to5_SolverOrder)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Reason_OnePref)->DenseRange(1, 5)->Iterations(1)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
