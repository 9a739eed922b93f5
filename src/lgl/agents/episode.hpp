// Runs one simulator episode with an agent and records a per-step trace and a summary.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

#include "lgl/agents/agent.hpp"
#include "lgl/agents/lgl_agent.hpp"
#include "lgl/htsl/formula.hpp"
#include "lgl/sim/simulator.hpp"

namespace lgl::agents {

/// The paper's experiment (section V): 4 lanes, 50 cars, 60 s episodes, the authors' 15 Hz control,
/// NDE traffic, the given density [-] and seed.
sim::SimConfig paper_sim_config(double density, std::uint64_t seed);

/// Options of make_agent that the command line exposes.
struct AgentOptions {
  double time_budget = 0.0;  ///< LGL: wall-clock budget per reasoning call [s]; <= 0: none, so that an
                             ///< episode is the same on every machine (latency is measured, not enforced)
  int horizon = kLglHorizon;  ///< LGL: reasoning horizon H [steps]
  guidance::LaneScope lane_scope = guidance::LaneScope::kAllLanes;  ///< LGL: which cars bound the area
  bool commit_lane_change = true;    ///< LGL: LglAgentParams::commit_lane_change
  bool hold_last_trajectory = true;  ///< LGL: LglAgentParams::hold_last_trajectory
  bool rescue_with_successors = false;  ///< LGL: LglAgentParams::rescue_with_successors
  double w3 = 0.0;                   ///< LGL: weight of U_cons in the ranking [-]
  std::vector<htsl::Preference> preferences;  ///< LGL: user preferences (LglAgentParams::preferences)
};

/// The agents by CLI name: "lgl" (LGL+Lattice), "lattice", "idm-mobil". Throws lgl::InputError otherwise.
std::unique_ptr<Agent> make_agent(std::string_view name, const AgentOptions& options = {});

/// One policy step of an episode (measured after the step).
struct TraceRow {
  int frame = 0;               ///< simulator frame after the step
  double time = 0.0;           ///< [s]
  double x = 0.0;              ///< ego x [m]
  double y = 0.0;              ///< ego y [m]
  double speed = 0.0;          ///< ego speed [m/s]
  int lane = 0;                ///< ego lane
  int target_lane = -1;        ///< lane the agent aimed at
  double acceleration = 0.0;   ///< commanded [m/s^2]
  double steering = 0.0;       ///< commanded [rad]
  double gap_front = 0.0;      ///< bumper gap to the leader [m] (inf: none)
  double ttc_front = 0.0;      ///< [s] (inf: not closing / none)
  double ttc_rear = 0.0;       ///< [s]
  bool rss_violation = false;  ///< R0 violated after the step
  bool reasoned = false;       ///< the reasoner ran in this step
  std::string fallback;        ///< fallback reason, empty if none
  double cycle_ms = 0.0;       ///< wall time of act() [ms]
};

struct EpisodeResult {
  std::string agent;             ///< agent name
  double density = 0.0;          ///< [-]
  std::uint64_t seed = 0;
  sim::EpisodeMetrics metrics;   ///< the simulator's episode metrics
  AgentCounters counters;        ///< the agent's counters at the end
  std::vector<TraceRow> trace;   ///< one row per policy step
};

/// Called after act() and before the simulator steps (for drawings).
using StepHook = std::function<void(const sim::Simulator&, const sim::Observation&, const Agent&)>;

/// Resets `simulator` with `seed` and `agent`, then steps until the episode is done.
EpisodeResult run_episode(sim::Simulator& simulator, Agent& agent, std::uint64_t seed, const StepHook& hook = {});

/// The trace as CSV with a header row. Numbers are written in the shortest form that reads back to the same
/// double (as `lgl sim`'s traces), infinities as "inf". Without `with_timing` the wall-clock column cycle_ms is
/// left out, so that the traces of two runs of one episode are equal byte for byte.
void write_trace_csv(std::ostream& out, const std::vector<TraceRow>& trace, bool with_timing = true);

/// A human-readable summary: mean speed, min TTC, success, lane changes, latency p50/p99, fallbacks. With
/// `paper_setting` (the episode ran in the paper's experiment, agents::paper_sim_config), mean speed and min TTC
/// stand beside the paper's Table I figures for the agent and density, where it has them.
void print_summary(std::ostream& out, const EpisodeResult& result, bool paper_setting);

}  // namespace lgl::agents
