// The agent interface shared by LGL+Lattice, the plain Lattice and IDM+MOBIL: observation -> ego command.
#pragma once

#include <array>
#include <chrono>
#include <string_view>
#include <vector>

#include "lgl/guidance/area.hpp"
#include "lgl/planning/trajectory.hpp"
#include "lgl/util/clock.hpp"
#include "lgl/sim/observation.hpp"
#include "lgl/sim/simulator.hpp"

namespace lgl::agents {

/// Why a cycle was handed to the emergency policy (IDM following in the current lane, no lane change).
enum class FallbackReason : int {
  kUnsat = 0,       ///< the reasoner found no safe next snapshot at all
  kTimeout,         ///< the reasoner ran out of time without a candidate
  kReasonerError,   ///< the reasoner threw (ill-formed problem); should not happen
  kEmptyArea,       ///< every candidate's guidance area was empty
  kNoTrajectory,    ///< the lattice found no trajectory in any non-empty area (or region)
};
inline constexpr int kFallbackReasonCount = 5;
const char* to_string(FallbackReason reason);

/// Why one planning attempt in a guidance area failed (index into AgentCounters::plan_failures).
enum PlanFailure : int {
  kPlanFailureNoCandidate = 0,  ///< the area proposed no end state (every cell too short / unreachable)
  kPlanFailureInfeasible,       ///< every end state broke a hard limit
  kPlanFailureColliding,        ///< every feasible end state collides with a predicted car
  kPlanFailureRss,              ///< collision-free trajectories, all rejected by the R0 check on the way
};

/// Running counts of one agent since construction (reset() clears them too).
struct AgentCounters {
  long cycles = 0;            ///< act() calls
  long reasoning_calls = 0;   ///< Reasoner::solve calls
  /// LGL: planned cycles that kept the executing S1 without reasoning: S0 unchanged, or (commit_lane_change)
  /// a lane change under way although S0 changed; committed_cycles included. "cycles reused S1" in the summary.
  long reused_cycles = 0;
  long planner_calls = 0;     ///< LatticePlanner::plan calls
  long empty_areas = 0;       ///< candidates skipped because their guidance area was empty
  long rss_rejected_plans = 0;  ///< LGL: collision-free candidate trajectories the lattice rejected for breaking R0
                                ///< on the way (every one cheaper than the trajectory it returned)
  long lane_change_commands = 0;  ///< IDM+MOBIL: lane changes decided
  long fallback_cycles = 0;   ///< cycles with no new plan, by reason in `fallbacks`: held_cycles + emergency-policy cycles
  /// LGL: reused cycles that tracked the trajectory of a committed lane change under way without re-planning (the
  /// hold test passed). Not fallbacks: a fallback cycle that holds a lane change under way is in held_cycles only.
  long committed_cycles = 0;
  /// LGL: reasoning cycles planned in a goal-free safe next snapshot because no goal-reaching one admitted a
  /// trajectory (LglAgentParams::rescue_with_successors). Not fallbacks.
  long rescued_cycles = 0;
  long shield_cycles = 0;     ///< LGL: cycles whose acceleration the R0 shield lowered
  long held_cycles = 0;       ///< LGL: of fallback_cycles, those driven by the last accepted trajectory, not the emergency policy
  std::array<long, kFallbackReasonCount> fallbacks{};  ///< fallback_cycles by reason
  /// LGL: failed plan_in calls by cause (kPlanFailure*), for areas on the ego's lane [0] / another lane [1].
  std::array<std::array<long, 4>, 2> plan_failures{};
  std::array<long, 2> plan_attempts{};  ///< LGL: plan_in calls, areas on the ego's lane [0] / another lane [1]
  std::vector<double> cycle_ms;  ///< wall time of every act() [ms]
  std::vector<double> lgl_ms;    ///< LGL+Lattice: wall time of reasoning + guidance + ranking, on cycles that reasoned [ms]
  double warmup_ms = 0.0;        ///< LGL: wall time of grounding the reasoner's shapes before the first cycle [ms]
  long grounding_calls = 0;      ///< LGL: reasoning calls that had to ground a shape (none after a complete warm-up)
};

/// What the last act() did, for traces and drawings. Pointers stay valid until the next act()/reset().
struct StepInfo {
  bool reasoned = false;                         ///< the reasoner ran this cycle
  /// No new plan this cycle (a fallback `reason` was counted). The emergency policy drove it, or, on a held cycle
  /// (AgentCounters::held_cycles), the last accepted trajectory did: then `trajectory` is set, else it is null.
  bool fallback = false;
  FallbackReason reason = FallbackReason::kUnsat;  ///< meaningful only if fallback
  int target_lane = -1;                          ///< lane aimed at (-1: unknown)
  const planning::Trajectory* trajectory = nullptr;  ///< trajectory tracked this cycle (planned or held), if any
  const guidance::GuidanceArea* area = nullptr;      ///< guidance area in use, if any
};

/// An ego controller run once per policy step.
class Agent {
 public:
  virtual ~Agent() = default;
  /// Forget everything from the previous episode (executing snapshot, trajectories, counters).
  virtual void reset() = 0;
  /// The command for the current observation.
  virtual sim::EgoCommand act(const sim::Observation& observation) = 0;
  [[nodiscard]] virtual std::string_view name() const = 0;
  [[nodiscard]] const AgentCounters& counters() const { return counters_; }
  [[nodiscard]] const StepInfo& last_step() const { return step_; }

 protected:
  void record_fallback(FallbackReason reason) {
    step_.fallback = true;
    step_.reason = reason;
    ++counters_.fallback_cycles;
    ++counters_.fallbacks[static_cast<int>(reason)];
  }
  AgentCounters counters_;
  StepInfo step_;
};

/// The p-quantile (0..1) of `samples` by linear interpolation between order statistics; 0 if empty.
double percentile(std::vector<double> samples, double p);

}  // namespace lgl::agents
