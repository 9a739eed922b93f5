// LGL+Lattice: HTSL reasoning picks a next logical snapshot, its guidance area bounds a lattice planner.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "lgl/agents/agent.hpp"
#include "lgl/agents/emergency.hpp"
#include "lgl/agents/guidance_region.hpp"
#include "lgl/evaluation/evaluator.hpp"
#include "lgl/guidance/area.hpp"
#include "lgl/htsl/formula.hpp"
#include "lgl/htsl/model.hpp"
#include "lgl/planning/lattice.hpp"
#include "lgl/planning/pure_pursuit.hpp"
#include "lgl/reasoning/reasoner.hpp"

namespace lgl::agents {

/// The reasoning horizon H of LGL+Lattice in the closed loop [steps]: 8, not the spec's 12, because the
/// 10-episode and Table I figures are measured with it (docs/agents.md; H = 12 is measured beside it by
/// lgl_bench_agents). The default of LglAgentParams, AgentOptions, `lgl run` and `lgl experiment`.
inline constexpr int kLglHorizon = 8;

/// Everything LGL+Lattice is tuned by. The lattice, pursuit and emergency parameters are shared
/// with the plain Lattice agent so that the two differ only in the sampling region.
struct LglAgentParams {
  htsl::RssParams rss;                  ///< RSS constants of the distance classes and the area
  htsl::SelectionParams selection;      ///< which cars enter the reasoning (150 m / 30 m)
  /// Horizon (kLglHorizon), weights w1..w3 as ReasoningParams; no time budget by default (0, unlike a
  /// lone reasoning call's 20 ms), so that an episode does not depend on the machine's load; the solver's
  /// own search order with preferences (fixed_witness_order false: faster, and the agent uses no witness;
  /// reset() starts a fresh Reasoner, so an episode stays deterministic).
  reasoning::ReasoningParams reasoning{.horizon = kLglHorizon, .time_budget = 0.0, .fixed_witness_order = false};
  /// User preferences `u : phi` (HTSL), weighed by w2 in the ranking (the paper's Pf1..Pf5); none by default.
  std::vector<htsl::Preference> preferences;
  guidance::GuidanceParams guidance;    ///< extent of the guidance area
  GuidanceRegionParams region;          ///< lattice samples inside the area
  planning::LatticeParams lattice;      ///< planner hyper-parameters
  planning::PurePursuitParams pursuit;  ///< tracking controller
  EmergencyParams emergency;            ///< fallback controller
  double obstacle_front_range = 200.0;  ///< cars further ahead are not given to the planner [m]
  double obstacle_rear_range = 100.0;   ///< cars further behind are not given to the planner [m]
  /// Pure pursuit follows the trajectory at observation time + this share of the observation's
  /// command_period (1/30 s at 15 Hz): the command is held for that period, so the reference at its
  /// middle is used. Tracking at the plan's first point would return its initial acceleration, which is
  /// the last command (the plan starts from it): a fixed point that holds the acceleration constant.
  double control_preview_share = 0.5;  ///< [-], in [0, 1]
  /// The lattice accepts only trajectories that keep R0 between now and their end (RssFrontValidator:
  /// keeps_rss_front); the area itself bounds only the end state.
  bool check_rss_on_the_way = true;
  double rss_check_extra_gap = 3.0;  ///< margin over the RSS distance in that check [m] (tracking error,
                                     ///< leaders braking below constant speed); 0 gave 1-7 R0 frames/episode
                                     ///< (historical, measured during development)
  double rss_recover_time = 2.0;  ///< a car already inside the margin must see it restored within this [s]
  /// How many of the lattice's cheapest collision-free candidates are checked for R0 on the way before the
  /// cycle falls back (PlanRequest::max_validated). Why not all: over 200 episodes at density 2.0, checking
  /// all gave 274 R0 frames against 72 (and halved the fallback cycles at densities 1.0 and 0.5, with 0 R0
  /// frames either way; docs/agents.md).
  int rss_candidates = 7;
  /// Commit to a lane change once started: while the executing S1's target lane differs from the lane
  /// the ego was in when it was chosen and the ego is not yet within `settle_offset` of the target
  /// lane's centre, the executing S1 is kept (its area recomputed from the fresh state, the lattice
  /// re-planning in it) even if the logical snapshot changed; the reasoner runs only if that fails.
  /// Safety is unchanged: the planner checks collisions with every car and the R0 re-check holds.
  bool commit_lane_change = true;
  double settle_offset = 0.5;  ///< |y - target lane centre| below which a lane change is complete [m]
  /// When no area holds a trajectory, keep tracking the last accepted trajectory while its remaining
  /// part (at least `hold_min_remaining` long) is collision-free, keeps R0 for the fresh state and does not
  /// end, still moving, deeper inside the standoff behind a stopped car (keeps_standoff), instead of the IDM
  /// lane-keeping fallback (which steers back to the nearest lane centre).
  bool hold_last_trajectory = true;
  /// Plan from the ego's state with its acceleration and curvature clamped to clamp_factor x the
  /// planner's limits (else a state beyond them makes every candidate infeasible at t = 0).
  bool clamp_initial_state = true;
  /// Last-line R0 shield: if the command would leave less than `shield_margin` [m] of R0 margin to a
  /// car ahead on a lane the ego overlaps one policy period later, brake at least at rss.a_brake_min.
  /// Why: the plan's R0 check assumes exact tracking and leaders at constant speed.
  bool shield = true;
  double shield_margin = 1.0;  ///< [m]
  /// The emergency policy brakes no harder than rss.a_brake_min while the ego keeps the RSS distance ahead
  /// (rss_capped_braking, emergency.hpp).
  bool rss_brake_cap = true;
  double clamp_factor = 0.9;  ///< [-]
  double hold_min_remaining = 1.0;  ///< [s]
  double hold_max_deviation = 1.0;  ///< the ego must be within this of the held trajectory's point [m]
  /// Ground every problem shape the episode can meet (ego + k cars, k = 0..2 x lanes) on the first
  /// act() after reset(), before that cycle is timed (see warm_up()).
  bool warm_up = true;
  /// When no goal-reaching candidate admits a trajectory, try the other safe next snapshots on another lane
  /// (goal-free one-step successors) before a fallback, so that a goal that only a queue of stopped cars leads
  /// to does not park the ego behind it. Off by default: soaks gained at densities 1.0 and 2.0 and lost at 1.5
  /// (docs/agents.md, "Rescue with a lane change").
  bool rescue_with_successors = false;
};

/// Throws std::invalid_argument naming the first field out of its range (e.g. rss_recover_time <= 0). The lattice, pursuit and region parameters are checked where they are used.
void validate(const LglAgentParams& params);

/// A valid logical snapshot of the ego plus `others` cars on `lanes` lanes, shaped as the agent's own
/// (what select_cars keeps: per lane at most one car ahead and one behind, within the selection ranges,
/// filled lane by lane, ahead first), for grounding that shape ahead (Reasoner::prepare validates it like
/// any problem, so it must satisfy htsl::validate and the sign-order rule: it is built by select_cars +
/// make_snapshot from cars at distinct positions). Throws std::invalid_argument unless
/// 0 <= others <= 2 x lanes and lanes >= 1, or if the ranges leave no room for the cars.
htsl::Scenario warm_up_snapshot(int others, int lanes, const htsl::SelectionParams& selection,
                                const htsl::RssParams& rss);

/// Each cycle: observation -> HTSL cars -> select_cars -> snapshot S0. If S0 equals the snapshot the
/// executing S1 was chosen from, the executing S1's area is recomputed from the fresh state and the
/// lattice re-plans in it; if that fails, or S0 changed, the reasoner runs (prototype §1.2). The
/// candidates are ranked by evaluation::rank with U_cons = mu(area ∩ previous area) and tried in
/// order: empty areas are skipped, the first whose area holds a lattice trajectory becomes the executing S1. Pure pursuit
/// tracks the trajectory. No candidate / no trajectory -> the emergency policy, counted by reason.
class LglLatticeAgent final : public Agent {
 public:
  explicit LglLatticeAgent(LglAgentParams params = {});
  ~LglLatticeAgent() override;
  /// Forgets the previous episode, the reasoner included (a fresh Reasoner, so no grounding, result or
  /// witness choice carries over): an episode gives the same result bit for bit whatever the agent ran
  /// before it.
  void reset() override;
  sim::EgoCommand act(const sim::Observation& observation) override;
  /// Grounds the reasoner's program for every snapshot shape an episode on `lanes` lanes can produce:
  /// the ego plus k = 0..2 x lanes selected cars (select_cars keeps at most 2 per lane), with the goal,
  /// preferences and predictions act() uses (none but the default goal: the shape key is then cars,
  /// lanes and H). Why: a new shape costs one grounding (tens of ms at H = 8..12), which otherwise fell
  /// on the first cycles that met each car count, in the middle of driving, and made the p99 latency.
  /// act() calls it on its first cycle after reset() (params.warm_up) unless it was already called for
  /// these lanes; its time is counted in warmup_ms(), not in the cycle or LGL latency.
  void warm_up(int lanes);
  /// Drops the executing S1 and the trajectories (the next act() reasons) but keeps the counters and the
  /// reasoner with its groundings: for benchmarks of the reasoning cycle.
  void forget_choice();
  /// Wall time spent in warm_up() since reset() [ms].
  [[nodiscard]] double warmup_ms() const { return counters_.warmup_ms; }
  /// Reasoning calls since reset() that had to ground a shape (none after a complete warm-up).
  [[nodiscard]] long grounding_calls() const { return counters_.grounding_calls; }
  [[nodiscard]] std::string_view name() const override { return "lgl"; }
  [[nodiscard]] const LglAgentParams& params() const { return params_; }
  /// The last reasoning result (candidates in the reasoner's order).
  [[nodiscard]] const reasoning::ReasoningResult& last_reasoning() const { return reasoning_; }
  /// U_cons of the executing candidate when it was chosen (guidance::measure, docs/guidance.md).
  [[nodiscard]] double last_consistency() const { return last_cons_; }

 private:
  /// Plans in `area`; on success the trajectory becomes the executing one. Failures are counted
  /// in counters_.plan_failures by cause.
  bool plan_in(const guidance::GuidanceArea& area, const sim::Observation& obs);
  /// The remaining part of the last accepted trajectory, if it may still be tracked (hold_last_trajectory).
  bool can_hold(const sim::Observation& obs);
  void ensure_planner(const sim::Road& road);
  /// The reasoning problem of a snapshot, the same for act() and warm_up() (so they share shapes).
  reasoning::ReasoningProblem make_problem(htsl::Scenario snapshot) const;
  /// The same with the goal `true`, for rescue_reasoner_: every safe next snapshot.
  reasoning::ReasoningProblem make_rescue_problem(const htsl::Scenario& snapshot) const;
  /// The areas of `result`'s candidates (from this cycle's cars) into candidate_areas_ and their ranking into
  /// ranked_; false if every area is empty.
  bool rank_candidates(const reasoning::ReasoningResult& result, const htsl::Scenario& snapshot, const sim::Observation& obs);
  /// Plans in the first ranked area that admits a trajectory; that candidate becomes the executing one
  /// (`snapshot` is moved into exec_s0_). False if none does.
  bool plan_ranked(const reasoning::ReasoningResult& result, htsl::Scenario& snapshot, const sim::Observation& obs);
  /// rescue_with_successors, once every goal-reaching candidate failed in the continuous world (e.g. all lead into
  /// a queue of stopped cars whose standoff the ego is already inside): ranks and tries the safe next snapshots
  /// on another lane that the goal search left out. True if one was planned. Sets `any_nonempty` if one of their
  /// areas was not empty and `reasoner_failed` if rescue_reasoner_ threw; adds its time to `lgl_ms` [ms].
  bool rescue(htsl::Scenario& snapshot, const sim::Observation& obs, bool& any_nonempty, bool& reasoner_failed,
              double& lgl_ms);
  /// New reasoners (reasoner_, and rescue_reasoner_ with rescue_with_successors): no grounding or result carries over.
  void fresh_reasoners();

  LglAgentParams params_;
  std::unique_ptr<reasoning::Reasoner> reasoner_;
  std::unique_ptr<reasoning::Reasoner> rescue_reasoner_;  ///< H = 1; only with rescue_with_successors
  htsl::FormulaPtr rescue_goal_;                          ///< `F true` for it: every safe next snapshot
  std::optional<planning::LatticePlanner> planner_;
  sim::Road planner_road_;
  // The executing choice.
  bool executing_ = false;
  htsl::Scenario exec_s0_;
  htsl::LogicalState exec_s1_;
  int exec_start_lane_ = -1;  ///< ego lane when the executing S1 was chosen
  std::optional<guidance::GuidanceArea> area_;       ///< area of the executing S1, this cycle
  std::optional<guidance::GuidanceArea> prev_area_;  ///< area used in the last planned cycle
  planning::Trajectory trajectory_;                  ///< last planned trajectory
  bool has_trajectory_ = false;
  planning::Trajectory scratch_;
  planning::Trajectory remaining_;  ///< scratch for can_hold
  reasoning::ReasoningResult reasoning_;
  double last_cons_ = 0.0;
  int warmed_lanes_ = -1;  ///< lanes of the last warm_up() since reset(), -1: none
  // Buffers reused between cycles.
  std::vector<htsl::Car> cars_;
  std::vector<planning::Obstacle> obstacles_;
  std::vector<guidance::GuidanceArea> candidate_areas_;
  std::vector<evaluation::RankedCandidate> ranked_;
};

}  // namespace lgl::agents
