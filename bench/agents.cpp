// One LGL+Lattice control cycle (observation -> command), on observations recorded from a 60 s
// high-density NDE episode. Reports per-cycle p50/p99 as counters (target: p99 <= 10 ms).
#include <benchmark/benchmark.h>

#include <chrono>
#include <vector>

#include "lgl/agents/episode.hpp"
#include "lgl/agents/lattice_agent.hpp"
#include "lgl/agents/lgl_agent.hpp"
#include "lgl/sim/simulator.hpp"

using namespace lgl;

namespace {

agents::LglAgentParams params(int horizon) {
  agents::LglAgentParams p;
  p.reasoning.horizon = horizon;
  p.reasoning.time_budget = 0.0;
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

// The episode's cycles in order: most keep the executing S1 (lattice only), some reason.
void BM_LglCycleEpisodeMix(benchmark::State& state) {
  const auto& obs = recorded();
  agents::LglLatticeAgent agent(params(static_cast<int>(state.range(0))));
  std::vector<double> ms;
  std::size_t i = 0;
  for (auto _ : state) {
    if (i == obs.size()) {
      i = 0;
      agent.reset();
    }
    const auto t0 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(agent.act(obs[i++]));
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  report(state, ms);
}
BENCHMARK(BM_LglCycleEpisodeMix)->Arg(8)->Arg(12)->Iterations(900)->Unit(benchmark::kMillisecond);

// Worst case: every cycle reasons (the agent is reset, so no S1 is kept).
void BM_LglCycleAlwaysReason(benchmark::State& state) {
  const auto& obs = recorded();
  agents::LglLatticeAgent agent(params(static_cast<int>(state.range(0))));
  std::vector<double> ms;
  std::size_t i = 0;
  for (auto _ : state) {
    agent.reset();
    const auto t0 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(agent.act(obs[i]));
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    i = (i + 7) % obs.size();
  }
  report(state, ms);
}
BENCHMARK(BM_LglCycleAlwaysReason)->Arg(4)->Arg(8)->Iterations(120)->Unit(benchmark::kMillisecond);

// The plain Lattice baseline's cycle on the same observations.
void BM_LatticeCycle(benchmark::State& state) {
  const auto& obs = recorded();
  agents::LatticeAgent agent;
  std::vector<double> ms;
  std::size_t i = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(agent.act(obs[i]));
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    i = (i + 1) % obs.size();
  }
  report(state, ms);
}
BENCHMARK(BM_LatticeCycle)->Iterations(900)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
