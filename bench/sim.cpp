// Simulation speed: frames per second with 50 other vehicles (IDM and NDE traffic), one core, plus
// heap allocations per frame (the step must not allocate).
#include <benchmark/benchmark.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "lgl/sim/simulator.hpp"

namespace {
std::atomic<long> g_allocations{0};
}  // namespace

// Counting replacement of the global allocator (malloc/free underneath; GCC 12's mismatch warning
// does not apply to a replaced operator new/delete pair).
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace {

using namespace lgl::sim;

void run(benchmark::State& state, TrafficModel model) {
  SimConfig cfg;
  cfg.traffic = model;
  cfg.vehicles_count = 50;
  cfg.duration = 60.0;
  cfg.policy_frequency = 15.0;
  Simulator sim(cfg);
  std::uint64_t seed = 0;
  sim.reset(seed);
  const EgoCommand idle = EgoCommand::meta_action(MetaAction::Idle);
  long frames = 0;
  long step_allocs = 0;
  for (auto _ : state) {
    if (sim.done()) {
      state.PauseTiming();
      sim.reset(++seed);
      state.ResumeTiming();
    }
    const long before = g_allocations.load(std::memory_order_relaxed);
    sim.step_frame(&idle);
    step_allocs += g_allocations.load(std::memory_order_relaxed) - before;
    ++frames;
  }
  state.counters["frames_per_s"] = benchmark::Counter(static_cast<double>(frames), benchmark::Counter::kIsRate);
  state.counters["allocs_per_frame"] = static_cast<double>(step_allocs) / static_cast<double>(frames);
  state.counters["episodes"] = static_cast<double>(seed + 1);
}

void BM_SimFrame_Idm50(benchmark::State& state) { run(state, TrafficModel::Idm); }
void BM_SimFrame_Nde50(benchmark::State& state) { run(state, TrafficModel::Nde); }

BENCHMARK(BM_SimFrame_Idm50)->MinTime(2.0);
BENCHMARK(BM_SimFrame_Nde50)->MinTime(2.0);

}  // namespace

BENCHMARK_MAIN();
