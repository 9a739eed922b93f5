#include "lgl/agents/episode.hpp"

#include <cmath>
#include <string>

#include <fmt/format.h>
#include <fmt/ostream.h>

#include "lgl/agents/idm_mobil_agent.hpp"
#include "lgl/agents/lattice_agent.hpp"
#include "lgl/agents/lgl_agent.hpp"
#include "lgl/util/decimal.hpp"
#include "lgl/util/error.hpp"

namespace lgl::agents {

sim::SimConfig paper_sim_config(double density, std::uint64_t seed) {
  if (!(density > 0.0) || !std::isfinite(density))
    throw InputError(fmt::format("--density: must be a positive number, got {}", density));
  sim::SimConfig c;
  c.lanes = 4;
  c.vehicles_count = 50;
  c.density = density;
  c.duration = 60.0;
  c.simulation_frequency = 15.0;
  c.policy_frequency = 15.0;
  c.traffic = sim::TrafficModel::Nde;
  c.seed = seed;
  return c;
}

std::unique_ptr<Agent> make_agent(std::string_view name, const AgentOptions& options) {
  if (name == "lgl") {
    LglAgentParams p;
    p.reasoning.time_budget = options.time_budget;
    p.reasoning.horizon = options.horizon;
    p.guidance.lane_scope = options.lane_scope;
    p.commit_lane_change = options.commit_lane_change;
    p.hold_last_trajectory = options.hold_last_trajectory;
    p.rescue_with_successors = options.rescue_with_successors;
    p.reasoning.w3 = options.w3;
    p.preferences = options.preferences;
    return std::make_unique<LglLatticeAgent>(p);
  }
  if (name == "lattice") return std::make_unique<LatticeAgent>();
  if (name == "idm-mobil") return std::make_unique<IdmMobilAgent>();
  throw InputError(fmt::format("--agent: unknown agent '{}' (expected lgl, lattice or idm-mobil)", name));
}

EpisodeResult run_episode(sim::Simulator& simulator, Agent& agent, std::uint64_t seed, const StepHook& hook) {
  EpisodeResult result;
  result.agent = std::string(agent.name());
  result.density = simulator.config().density;
  result.seed = seed;
  simulator.reset(seed);
  agent.reset();
  sim::Observation obs;
  const auto steps = static_cast<std::size_t>(simulator.config().duration * simulator.config().policy_frequency) + 1;
  result.trace.reserve(steps);
  while (!simulator.done()) {
    simulator.observe(obs);
    const sim::EgoCommand command = agent.act(obs);
    if (hook) hook(simulator, obs, agent);
    const StepInfo info = agent.last_step();
    const double cycle_ms = agent.counters().cycle_ms.empty() ? 0.0 : agent.counters().cycle_ms.back();
    simulator.step(command);
    const sim::FrameMetrics& fm = simulator.frame_metrics();
    simulator.observe(obs);
    TraceRow row;
    row.frame = simulator.frame();
    row.time = simulator.time();
    row.x = obs.ego.x;
    row.y = obs.ego.y;
    row.speed = fm.speed;
    row.lane = obs.ego.lane;
    row.target_lane = info.target_lane;
    row.acceleration = command.acceleration;
    row.steering = command.steering;
    row.gap_front = fm.gap_front;
    row.ttc_front = fm.ttc_front;
    row.ttc_rear = fm.ttc_rear;
    row.rss_violation = fm.rss_violation;
    row.reasoned = info.reasoned;
    if (info.fallback) row.fallback = to_string(info.reason);
    row.cycle_ms = cycle_ms;
    result.trace.push_back(std::move(row));
  }
  result.metrics = simulator.metrics();
  result.counters = agent.counters();
  return result;
}

namespace {

// Table I of the paper (section V): mean speed [m/s] and min TTC [s] by agent and density.
struct PaperFigures {
  const char* agent;
  double density;
  const char* method;
  const char* speed;
  const char* min_ttc;
};
constexpr PaperFigures kPaperTable1[] = {
    {"lgl", 1.0, "LGL+Lattice", "24.75", "1.98"},  {"lattice", 1.0, "Lattice", "24.82", "0.52"},
    {"dqn", 1.0, "RL", "27.86", "0.83"},           {"idm-mobil", 1.0, "IDM+MOBIL", "21.94", "11.76"},
    {"lgl", 0.5, "LGL+Lattice", "28.42", "3.06"},  {"lattice", 0.5, "Lattice", "28.37", "2.86"},
    {"dqn", 0.5, "RL", "29.14", "1.61"},           {"idm-mobil", 0.5, "IDM+MOBIL", "25.80", "16.15"},
};

const PaperFigures* paper_figures(std::string_view agent, double density) {
  for (const PaperFigures& f : kPaperTable1)
    if (f.agent == agent && f.density == density) return &f;
  return nullptr;
}

}  // namespace

void write_trace_csv(std::ostream& out, const std::vector<TraceRow>& trace, bool with_timing) {
  const auto num = [](double x) { return round_trip_text(x); };
  out << "frame,time,x,y,speed,lane,target_lane,acceleration,steering,gap_front,ttc_front,ttc_rear,"
         "rss_violation,reasoned,fallback"
      << (with_timing ? ",cycle_ms\n" : "\n");
  for (const TraceRow& r : trace) {
    out << r.frame << ',' << num(r.time) << ',' << num(r.x) << ',' << num(r.y) << ',' << num(r.speed) << ','
        << r.lane << ',' << r.target_lane << ',' << num(r.acceleration) << ',' << num(r.steering) << ','
        << num(r.gap_front) << ',' << num(r.ttc_front) << ',' << num(r.ttc_rear) << ',' << (r.rss_violation ? 1 : 0)
        << ',' << (r.reasoned ? 1 : 0) << ',' << r.fallback;
    if (with_timing) out << ',' << num(r.cycle_ms);
    out << '\n';
  }
}

void print_summary(std::ostream& out, const EpisodeResult& r, bool paper_setting) {
  const sim::EpisodeMetrics& m = r.metrics;
  const AgentCounters& c = r.counters;
  fmt::print(out, "agent {}  density {}  seed {}  duration {:.1f} s ({} frames)\n", r.agent, r.density, r.seed, m.time,
             m.frames);
  const PaperFigures* paper = paper_setting ? paper_figures(r.agent, r.density) : nullptr;
  fmt::print(out, "mean speed      {:.2f} m/s{}\n", m.mean_speed,
             paper ? fmt::format("   (paper {}, {} density: {})", paper->method, r.density == 1.0 ? "high" : "low",
                                 paper->speed)
                   : "");
  fmt::print(out, "min TTC front   {:.2f} s{}\n", m.min_ttc_front,
             paper ? fmt::format("     (paper: {})", paper->min_ttc) : "");
  fmt::print(out, "min TTC rear    {:.2f} s\n", m.min_ttc_rear);
  fmt::print(out, "success         {}  (crashed: {})\n", m.success ? "yes" : "no", m.crashed ? "yes" : "no");
  fmt::print(out, "lane changes    {}  (left {}, right {})\n", m.lane_changes, m.lane_changes_left, m.lane_changes_right);
  fmt::print(out, "overtakes       {}  (left {}, right {}; pull-outs from behind: left {}, right {})\n",
             m.overtakes_left + m.overtakes_right, m.overtakes_left, m.overtakes_right, m.pull_out_overtakes_left,
             m.pull_out_overtakes_right);
  fmt::print(out, "R0 violation    {} frames\n", m.rss_violation_frames);
  fmt::print(out, "cycle latency   p50 {:.2f} ms  p99 {:.2f} ms  max {:.2f} ms  ({} cycles)\n", percentile(c.cycle_ms, 0.5),
             percentile(c.cycle_ms, 0.99), percentile(c.cycle_ms, 1.0), c.cycles);
  if (c.reasoning_calls > 0)
    fmt::print(out, "LGL latency     p50 {:.2f} ms  p99 {:.2f} ms  ({} reasoning calls, {} cycles reused S1, {} empty areas)\n",
               percentile(c.lgl_ms, 0.5), percentile(c.lgl_ms, 0.99), c.reasoning_calls, c.reused_cycles, c.empty_areas);
  if (c.warmup_ms > 0.0 || c.grounding_calls > 0)
    fmt::print(out, "LGL warm-up     {:.1f} ms grounding the reasoner before the first cycle; {} groundings while driving\n",
               c.warmup_ms, c.grounding_calls);
  if (c.shield_cycles > 0) fmt::print(out, "R0 shield       braked in {} cycles\n", c.shield_cycles);
  if (c.rss_rejected_plans > 0) fmt::print(out, "R0-rejected     {} candidate trajectories\n", c.rss_rejected_plans);
  fmt::print(out, "fallbacks       {} cycles:", c.fallback_cycles);
  for (int i = 0; i < kFallbackReasonCount; ++i)
    fmt::print(out, " {}={}", to_string(static_cast<FallbackReason>(i)), c.fallbacks[i]);
  if (c.held_cycles > 0) fmt::print(out, " (held last trajectory in {})", c.held_cycles);
  if (c.committed_cycles > 0) fmt::print(out, "; not fallbacks: {} committed cycles tracked a lane change under way", c.committed_cycles);
  if (c.rescued_cycles > 0)
    fmt::print(out, "{} {} cycles planned in a goal-free next snapshot", c.committed_cycles > 0 ? "," : "; not fallbacks:",
               c.rescued_cycles);
  fmt::print(out, "\n");
  long failures = 0;
  for (const auto& by_lane : c.plan_failures)
    for (long n : by_lane) failures += n;
  if (failures > 0) {
    static constexpr const char* kCause[] = {"no_candidate", "infeasible", "colliding", "r0_recheck"};
    for (int lane = 0; lane < 2; ++lane) {
      fmt::print(out, "plan failures   {} ({} attempts):", lane == 0 ? "keep lane " : "other lane", c.plan_attempts[lane]);
      for (int i = 0; i < 4; ++i) fmt::print(out, " {}={}", kCause[i], c.plan_failures[lane][i]);
      fmt::print(out, "\n");
    }
  }
}

}  // namespace lgl::agents
