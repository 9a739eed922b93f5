// One LGL+Lattice control cycle (observation -> command), on observations recorded from a 60 s
// high-density NDE episode. Reports per-cycle p50/p99 as counters (target: p99 <= 10 ms). The reasoner's
// warm-up (grounding every snapshot shape before the first cycle, LglLatticeAgent::warm_up) is run
// outside the timed cycles and reported on its own (warmup_ms); ground_calls counts timed cycles that
// still had to ground a shape (0 when the warm-up covered them).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <vector>

#include "lgl/agents/episode.hpp"
#include "lgl/agents/lattice_agent.hpp"
#include "lgl/agents/lgl_agent.hpp"
#include "lgl/sim/simulator.hpp"

using namespace lgl;

namespace {

agents::LglAgentParams params(int horizon, bool warm_up = true) {
  agents::LglAgentParams p;
  p.reasoning.horizon = horizon;
  p.reasoning.time_budget = 0.0;
  p.warm_up = warm_up;
  return p;
}

// The observations an LGL+Lattice ego sees in one episode (seed 1, density 1.0).
const std::vector<sim::Observation>& recorded() {
  static const std::vector<sim::Observation> obs = [] {
    std::vector<sim::Observation> out;
    sim::Simulator simulator(agents::paper_sim_config(1.0, 1));
    agents::LglLatticeAgent agent(params(8));
    simulator.reset(1);
    sim::Observation o;
    while (!simulator.done()) {
      simulator.observe(o);
      out.push_back(o);
      simulator.step(agent.act(o));
    }
    return out;
  }();
  return obs;
}

void report(benchmark::State& state, std::vector<double> ms) {
  state.counters["p50_ms"] = agents::percentile(ms, 0.50);
  state.counters["p99_ms"] = agents::percentile(ms, 0.99);
  state.counters["max_ms"] = agents::percentile(ms, 1.0);
}

// The agent's own figures: reasoning + guidance + ranking on reasoning cycles, warm-up, groundings.
void report_agent(benchmark::State& state, const agents::LglLatticeAgent& agent, double warmup_ms, long ground_calls) {
  state.counters["lgl_p50_ms"] = agents::percentile(agent.counters().lgl_ms, 0.50);
  state.counters["lgl_p99_ms"] = agents::percentile(agent.counters().lgl_ms, 0.99);
  state.counters["warmup_ms"] = warmup_ms;
  state.counters["ground_calls"] = static_cast<double>(ground_calls);
}

// The episode's cycles in order: most keep the executing S1 (lattice only), some reason. Arguments:
// H, warm-up (1) or not (0: shapes are grounded by the first cycle that meets them, as before).
void BM_LglCycleEpisodeMix(benchmark::State& state) {
  const auto& obs = recorded();
  const bool warm = state.range(1) != 0;
  agents::LglLatticeAgent agent(params(static_cast<int>(state.range(0)), warm));
  double warmup_ms = 0.0;
  long ground_calls = 0;
  auto start_episode = [&] {  // untimed
    if (warm) agent.warm_up(obs.front().road.lanes);
    warmup_ms = std::max(warmup_ms, agent.warmup_ms());
  };
  start_episode();
  std::vector<double> ms;
  std::size_t i = 0;
  for (auto _ : state) {
    if (i == obs.size()) {
      state.PauseTiming();
      i = 0;
      ground_calls += agent.grounding_calls();
      agent.reset();
      start_episode();
      state.ResumeTiming();
    }
    const auto t0 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(agent.act(obs[i++]));
    ms.push_back(lgl::ms_since(t0));
  }
  report(state, ms);
  report_agent(state, agent, warmup_ms, ground_calls + agent.grounding_calls());
}
BENCHMARK(BM_LglCycleEpisodeMix)
    ->Args({8, 1})
    ->Args({12, 1})
    ->Args({8, 0})
    ->Args({12, 0})
    ->ArgNames({"H", "warm"})
    ->Iterations(900)
    ->Unit(benchmark::kMillisecond);

// Worst case: every cycle reasons (forget_choice(): no S1 is kept; the reasoner keeps its groundings).
void BM_LglCycleAlwaysReason(benchmark::State& state) {
  const auto& obs = recorded();
  agents::LglLatticeAgent agent(params(static_cast<int>(state.range(0))));
  agent.warm_up(obs.front().road.lanes);  // untimed
  std::vector<double> ms;
  std::size_t i = 0;
  for (auto _ : state) {
    agent.forget_choice();
    const auto t0 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(agent.act(obs[i]));
    ms.push_back(lgl::ms_since(t0));
    i = (i + 7) % obs.size();
  }
  report(state, ms);
  report_agent(state, agent, agent.warmup_ms(), agent.grounding_calls());
}
BENCHMARK(BM_LglCycleAlwaysReason)->Arg(4)->Arg(8)->Arg(12)->ArgName("H")->Iterations(120)->Unit(benchmark::kMillisecond);

// The plain Lattice baseline's cycle on the same observations.
void BM_LatticeCycle(benchmark::State& state) {
  const auto& obs = recorded();
  agents::LatticeAgent agent;
  std::vector<double> ms;
  std::size_t i = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(agent.act(obs[i]));
    ms.push_back(lgl::ms_since(t0));
    i = (i + 1) % obs.size();
  }
  report(state, ms);
}
BENCHMARK(BM_LatticeCycle)->Iterations(900)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
