#include "lgl/agents/lgl_agent.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <stdexcept>

#include <fmt/format.h>

#include "lgl/agents/lattice_agent.hpp"
#include "lgl/agents/perception.hpp"
#include "lgl/util/param_check.hpp"
#include "lgl/agents/rss_check.hpp"
#include "lgl/evaluation/evaluator.hpp"
#include "lgl/guidance/measure.hpp"
#include "lgl/htsl/parser.hpp"

namespace lgl::agents {
namespace {
// The rescue reasoner's: one step (the goal `true` holds after any safe step), otherwise the agent's.
reasoning::ReasoningParams rescue_params(reasoning::ReasoningParams p) {
  p.horizon = 1;
  return p;
}

// Keeps the successors a rescue may still try: a lane change leads out, the ego's own lane is what the goal
// candidates already tried, and so is every next snapshot among them (review 35: 96 % of the other-lane
// successors were).
void keep_untried_lane_changes(std::vector<reasoning::Candidate>& successors, const std::vector<reasoning::Candidate>& tried,
                               int ego_lane) {
  std::erase_if(successors, [&](const reasoning::Candidate& c) {
    return c.next.lane[0] == ego_lane || std::any_of(tried.begin(), tried.end(), [&](const reasoning::Candidate& g) {
             return g.action == c.action && g.next == c.next;
           });
  });
}
}  // namespace

htsl::Scenario warm_up_snapshot(int others, int lanes, const htsl::SelectionParams& selection,
                                const htsl::RssParams& rss) {
  if (lanes < 1) throw std::invalid_argument(fmt::format("warm_up_snapshot: lanes must be >= 1, got {}", lanes));
  if (others < 0 || others > 2 * lanes)
    throw std::invalid_argument(
        fmt::format("warm_up_snapshot: others must be in 0..{} for {} lanes, got {}", 2 * lanes, lanes, others));
  // Ego on lane 0 at s = 0; slot i goes to lane i / 2, ahead (even i) or behind (odd i), at distinct s
  // strictly inside the selection ranges so that select_cars keeps exactly these cars.
  std::vector<htsl::Car> cars;
  cars.push_back(htsl::Car{"ego", 0, 0.0, 30.0, 5.0});
  for (int i = 0; i < others; ++i) {
    const int lane = i / 2;
    const double frac = (lane + 1.0) / (lanes + 1.0);  // in (0, 1), distinct per lane
    const bool ahead = i % 2 == 0;
    const double s = ahead ? frac * selection.front_range : -frac * selection.rear_range;
    if (s == 0.0) throw std::invalid_argument("warm_up_snapshot: the selection ranges leave no room for the cars");
    cars.push_back(htsl::Car{fmt::format("w{}", i), lane, s, ahead ? 25.0 : 32.0, 5.0});
  }
  const std::vector<htsl::Car> selected = htsl::select_cars(cars, lanes, selection);
  if (selected.size() != cars.size())
    throw std::invalid_argument("warm_up_snapshot: the selection ranges leave no room for the cars");
  return htsl::make_snapshot(selected, lanes, rss);
}

void validate(const LglAgentParams& p) {
  guidance::validate(p.guidance);
  htsl::validate(p.rss);
  validate(p.emergency);
  require_non_negative(p.selection.front_range, "selection.front_range");
  require_non_negative(p.selection.rear_range, "selection.rear_range");
  require_non_negative(p.obstacle_front_range, "obstacle_front_range");
  require_non_negative(p.obstacle_rear_range, "obstacle_rear_range");
  require_share(p.control_preview_share, "control_preview_share");
  require_non_negative(p.rss_check_extra_gap, "rss_check_extra_gap");
  require_positive(p.rss_recover_time, "rss_recover_time");
  if (p.rss_candidates < 1)
    throw std::invalid_argument(fmt::format("rss_candidates: must be >= 1, got {}", p.rss_candidates));
  require_positive(p.settle_offset, "settle_offset");
  require_non_negative(p.shield_margin, "shield_margin");
  require_positive_at_most(p.clamp_factor, 1.0, "clamp_factor");
  require_non_negative(p.hold_min_remaining, "hold_min_remaining");
  require_positive(p.hold_max_deviation, "hold_max_deviation");
}

LglLatticeAgent::LglLatticeAgent(LglAgentParams params) : params_(std::move(params)) {
  fresh_reasoners();
  if (params_.rescue_with_successors) rescue_goal_ = htsl::parse_formula("F true");
  validate(params_);
}

void LglLatticeAgent::fresh_reasoners() {
  reasoner_ = std::make_unique<reasoning::Reasoner>(params_.reasoning);
  if (params_.rescue_with_successors) rescue_reasoner_ = std::make_unique<reasoning::Reasoner>(rescue_params(params_.reasoning));
}

LglLatticeAgent::~LglLatticeAgent() = default;

void LglLatticeAgent::reset() {
  forget_choice();
  // A fresh reasoner: with the solver's own search order, which of several equally good witnesses it
  // returns depends on the calls it served (and so would its result cache), so an episode could depend on
  // the episodes before it.
  fresh_reasoners();
  warmed_lanes_ = -1;
  counters_ = {};
  step_ = {};
}

void LglLatticeAgent::forget_choice() {
  executing_ = false;
  exec_s0_ = {};
  exec_s1_ = {};
  exec_start_lane_ = -1;
  area_.reset();
  prev_area_.reset();
  has_trajectory_ = false;
  trajectory_.points.clear();
  reasoning_ = {};
  last_cons_ = 0.0;
}

namespace {
// Whether every car of the executing snapshot is still observed. One that left (a sensor range, say) ends a
// lane-change commitment: S1's area cannot be recomputed without it (compute_area throws), so the cycle
// re-reasons from what is observed instead.
bool all_observed(const std::vector<std::string>& ids, const std::vector<htsl::Car>& cars) {
  return std::all_of(ids.begin(), ids.end(), [&](const std::string& id) {
    return std::any_of(cars.begin(), cars.end(), [&](const htsl::Car& c) { return c.id == id; });
  });
}

}  // namespace

reasoning::ReasoningProblem LglLatticeAgent::make_rescue_problem(const htsl::Scenario& snapshot) const {
  reasoning::ReasoningProblem problem = make_problem(snapshot);
  problem.goal = rescue_goal_;
  return problem;
}

reasoning::ReasoningProblem LglLatticeAgent::make_problem(htsl::Scenario snapshot) const {
  reasoning::ReasoningProblem problem;  // the default goal (overtake all), no predictions
  problem.snapshot = std::move(snapshot);
  problem.preferences = params_.preferences;
  return problem;
}

void LglLatticeAgent::warm_up(int lanes) {
  const auto start = std::chrono::steady_clock::now();
  for (int k = 0; k <= 2 * lanes; ++k) {
    try {
      const htsl::Scenario snapshot = warm_up_snapshot(k, lanes, params_.selection, params_.rss);
      reasoner_->prepare(make_problem(snapshot));
      if (params_.rescue_with_successors) rescue_reasoner_->prepare(make_rescue_problem(snapshot));
    } catch (const std::exception&) {
      // E.g. a preference that names a real car id, unknown to the synthetic snapshot: that shape is
      // grounded on first use instead, and a real error shows there as a counted reasoner fallback.
    }
  }
  warmed_lanes_ = lanes;
  counters_.warmup_ms += ms_since(start);
}

void LglLatticeAgent::ensure_planner(const sim::Road& road) {
  if (planner_ && planner_road_.lanes == road.lanes && planner_road_.lane_width == road.lane_width) return;
  planner_.emplace(params_.lattice, planning::RoadGeometry{road.lanes, road.lane_width});
  planner_road_ = road;
}

bool LglLatticeAgent::can_hold(const sim::Observation& obs) {
  if (!params_.hold_last_trajectory || !has_trajectory_ || trajectory_.points.empty()) return false;
  const double now = obs.time - trajectory_.t0;
  remaining_.points.clear();
  remaining_.t0 = obs.time;
  remaining_.end = trajectory_.end;
  // Starts with the plan's state now: samples are 0.1 s apart and cycles 1/15 s, so the first sample at or
  // after now lay up to 2 m ahead of a perfectly tracking ego at 30 m/s, and the deviation test below
  // refused that hold (review16: 38 % of cycles).
  planning::TrajectoryPoint first = planning::state_at(trajectory_, now);
  first.t = 0.0;
  remaining_.points.push_back(first);
  for (const planning::TrajectoryPoint& p : trajectory_.points) {
    if (p.t <= now + 1e-9) continue;
    planning::TrajectoryPoint q = p;
    q.t -= now;
    remaining_.points.push_back(q);
  }
  if (remaining_.points.size() < 2 || remaining_.points.back().t < params_.hold_min_remaining) return false;
  // The ego must still be on the trajectory (else pursuit would not follow what was checked).
  const planning::TrajectoryPoint& p0 = remaining_.points.front();
  if (std::hypot(p0.x - obs.ego.x, p0.y - obs.ego.y) > params_.hold_max_deviation) return false;
  // Check from the ego's actual position (the first point is replaced by it).
  remaining_.points.front().x = obs.ego.x;
  remaining_.points.front().y = obs.ego.y;
  remaining_.points.front().speed = obs.ego.speed;
  if (planner_->trajectory_collides(remaining_, obstacles_)) return false;
  if (!keeps_standoff(remaining_, obstacles_, obs, params_.guidance.standoff, params_.lattice.ego_length)) return false;
  return keeps_rss_front(remaining_, obstacles_, obs.road, params_.rss, params_.lattice.ego_length,
                         params_.lattice.ego_width, params_.rss_check_extra_gap, /*exempt_cut_ins=*/false);
}

bool LglLatticeAgent::plan_in(const guidance::GuidanceArea& area, const sim::Observation& obs) {
  const planning::SltvBoxRegion region = guidance_region(area, planner_->road(), params_.region);
  planning::PlanRequest request;
  request.ego = planning::motion_state(ego_bicycle(obs), params_.lattice.ego_length);
  if (params_.clamp_initial_state) {
    // The plan's first point is the ego's state; a command outside the planner's limits (the
    // emergency IDM brakes below -10 m/s^2; lane-keeping steering of 0.05 rad at 30 m/s is 9 m/s^2
    // lateral) made every candidate infeasible at t = 0 and the next cycle fell back again. The plan
    // starts from the nearest state inside the limits instead; pursuit absorbs the difference.
    const planning::LatticeParams& lp = params_.lattice;
    const double f = params_.clamp_factor;
    request.ego.acceleration = std::clamp(request.ego.acceleration, -f * lp.decel_max, f * lp.accel_max);
    double kappa_max = f * lp.curvature_max;
    const double v2 = request.ego.speed * request.ego.speed;
    if (v2 > 1e-6) kappa_max = std::min(kappa_max, f * lp.lateral_accel_max / v2);
    request.ego.curvature = std::clamp(request.ego.curvature, -kappa_max, kappa_max);
  }
  request.region = &region;
  request.obstacles = obstacles_;
  request.previous = has_trajectory_ ? &trajectory_ : nullptr;
  request.t_now = obs.time;
  // The planner returns its cheapest trajectory that also keeps R0 on the way (the area bounds only the end
  // state), among its rss_candidates cheapest collision-free ones.
  const RssFrontValidator keeps_r0(obstacles_, obs.road, params_.rss, params_.lattice.ego_length,
                                   params_.lattice.ego_width, params_.rss_check_extra_gap, params_.rss_recover_time);
  if (params_.check_rss_on_the_way) request.validator = &keeps_r0;
  request.max_validated = params_.rss_candidates;
  const int side = area.lane() == obs.ego.lane ? 0 : 1;
  ++counters_.plan_attempts[side];
  ++counters_.planner_calls;
  const planning::PlanResult result = planner_->plan(request, scratch_);
  counters_.rss_rejected_plans += result.stats.rejected;
  if (!result.ok()) {
    auto& by_cause = counters_.plan_failures[side];
    if (result.status == planning::PlanStatus::kNoCandidate) ++by_cause[kPlanFailureNoCandidate];
    else if (result.status == planning::PlanStatus::kAllInfeasible) ++by_cause[kPlanFailureInfeasible];
    else if (result.status == planning::PlanStatus::kAllColliding) ++by_cause[kPlanFailureColliding];
    else ++by_cause[kPlanFailureRss];
    return false;
  }
  std::swap(scratch_, trajectory_);
  has_trajectory_ = true;
  return true;
}

bool LglLatticeAgent::rank_candidates(const reasoning::ReasoningResult& result, const htsl::Scenario& snapshot,
                                      const sim::Observation& obs) {
  // Areas and ranking (evaluation layer): utility + w3 * U_cons; an empty area is not admissible.
  candidate_areas_.clear();
  for (const reasoning::Candidate& c : result.candidates)
    candidate_areas_.push_back(guidance::compute_area(cars_, snapshot.cars, c.next, obs.time, params_.rss, params_.guidance));
  const auto consistency = [this](const reasoning::Candidate&, std::size_t i) -> std::optional<double> {
    const guidance::GuidanceArea& area = candidate_areas_[i];
    if (area.empty()) return std::nullopt;
    return prev_area_ ? guidance::measure(area, *prev_area_) : 0.0;
  };
  ranked_ = evaluation::rank(result.candidates, evaluation::evaluation_params(params_.reasoning), consistency);
  counters_.empty_areas += static_cast<long>(result.candidates.size() - ranked_.size());
  return !ranked_.empty();
}

bool LglLatticeAgent::plan_ranked(const reasoning::ReasoningResult& result, htsl::Scenario& snapshot,
                                  const sim::Observation& obs) {
  for (const evaluation::RankedCandidate& rc : ranked_) {
    const std::size_t idx = rc.index;
    guidance::GuidanceArea& area = candidate_areas_[idx];
    if (!plan_in(area, obs)) continue;
    executing_ = true;
    exec_s0_ = std::move(snapshot);
    exec_s1_ = result.candidates[idx].next;
    exec_start_lane_ = obs.ego.lane;
    area_.emplace(std::move(area));  // candidate_areas_ is refilled on the next reasoning cycle
    last_cons_ = rc.u_cons;
    return true;
  }
  return false;
}

bool LglLatticeAgent::rescue(htsl::Scenario& snapshot, const sim::Observation& obs, bool& any_nonempty,
                             bool& reasoner_failed, double& lgl_ms) {
  const auto start = std::chrono::steady_clock::now();
  reasoning::ReasoningResult successors;
  try {
    successors = rescue_reasoner_->solve(make_rescue_problem(snapshot));
    if (successors.stats.ground_ms > 0.0) ++counters_.grounding_calls;
  } catch (const std::exception&) {
    reasoner_failed = true;
  }
  keep_untried_lane_changes(successors.candidates, reasoning_.candidates, snapshot.states[0].lane[0]);
  any_nonempty = rank_candidates(successors, snapshot, obs) || any_nonempty;
  lgl_ms += ms_since(start);
  const bool planned = plan_ranked(successors, snapshot, obs);
  if (planned) ++counters_.rescued_cycles;
  return planned;
}

sim::EgoCommand LglLatticeAgent::act(const sim::Observation& obs) {
  check_observation(obs);  // before anything reads it, the warm-up's lane count included
  if (params_.warm_up && warmed_lanes_ != obs.road.lanes) warm_up(obs.road.lanes);  // before the cycle is timed
  const auto cycle_start = std::chrono::steady_clock::now();
  step_ = {};
  ++counters_.cycles;
  ensure_planner(obs.road);
  to_htsl_cars(obs, cars_);
  to_obstacles(obs, params_.obstacle_front_range, params_.obstacle_rear_range, obstacles_);
  const std::vector<htsl::Car> selected = htsl::select_cars(cars_, obs.road.lanes, params_.selection);
  htsl::Scenario snapshot = htsl::make_snapshot(selected, obs.road.lanes, params_.rss);

  bool planned = false;
  // Keep the executing S1 while the logical snapshot is unchanged (same cars, same lanes and classes),
  // and, with commit_lane_change, while the lane change it started is not complete.
  const bool same_snapshot =
      executing_ && snapshot.cars == exec_s0_.cars && snapshot.states[0] == exec_s0_.states[0];
  const bool changing_lane =
      executing_ && params_.commit_lane_change && area_ && area_->lane() != exec_start_lane_ &&
      std::abs(obs.ego.y - obs.road.lane_center_y(area_->lane())) > params_.settle_offset &&
      all_observed(exec_s0_.cars, cars_);
  if (same_snapshot || changing_lane) {
    area_.emplace(guidance::compute_area(cars_, exec_s0_.cars, exec_s1_, obs.time, params_.rss, params_.guidance));
    if (changing_lane && can_hold(obs)) {
      // Mid-lane-change: follow the manoeuvre already under way. Re-planning from each new state
      // re-starts it with the area's (moving) T in [1, 4] s, so the ego crept sideways (0.3 m in 1 s)
      // and never reached the target lane before the next snapshot change.
      planned = true;
      ++counters_.reused_cycles;
      ++counters_.committed_cycles;
    } else if (!area_->empty() && plan_in(*area_, obs)) {
      planned = true;
      ++counters_.reused_cycles;
    }
  }

  if (!planned) {
    executing_ = false;
    const auto lgl_start = std::chrono::steady_clock::now();
    step_.reasoned = true;
    ++counters_.reasoning_calls;
    bool reasoned_ok = true;
    try {
      reasoning_ = reasoner_->solve(make_problem(snapshot));
      if (reasoning_.stats.ground_ms > 0.0) ++counters_.grounding_calls;
    } catch (const std::exception&) {
      reasoned_ok = false;
      reasoning_ = {};
    }
    if (!reasoned_ok) {
      counters_.lgl_ms.push_back(ms_since(lgl_start));
      record_fallback(FallbackReason::kReasonerError);
    } else if (reasoning_.candidates.empty()) {
      counters_.lgl_ms.push_back(ms_since(lgl_start));
      record_fallback(reasoning_.status == reasoning::ReasoningStatus::kTimeout ? FallbackReason::kTimeout
                                                                                : FallbackReason::kUnsat);
    } else {
      bool any_nonempty = rank_candidates(reasoning_, snapshot, obs);
      double lgl_ms = ms_since(lgl_start);  // reasoning, areas and ranking; not the planning
      planned = plan_ranked(reasoning_, snapshot, obs);
      bool rescue_failed = false;  // the rescue's reasoner threw
      if (!planned && params_.rescue_with_successors && !reasoning_.goal_free)
        planned = rescue(snapshot, obs, any_nonempty, rescue_failed, lgl_ms);
      counters_.lgl_ms.push_back(lgl_ms);
      if (!planned)
        record_fallback(rescue_failed   ? FallbackReason::kReasonerError
                        : any_nonempty ? FallbackReason::kNoTrajectory
                                       : FallbackReason::kEmptyArea);
    }
  }

  sim::EgoCommand command;
  bool track_trajectory = true;  // pure pursuit on trajectory_ (planned or held), else the emergency policy
  if (planned) {
    prev_area_ = area_;
    step_.trajectory = &trajectory_;
    step_.area = &*area_;
    step_.target_lane = area_->lane();
  } else if (can_hold(obs)) {
    // Still a fallback cycle (counted by reason), but driven by the last accepted trajectory, which is
    // collision-free and keeps R0 from the fresh state: no swerve back to the nearest lane centre.
    // A lane change under way stays the executing choice; otherwise the next cycle reasons again.
    executing_ = changing_lane;
    if (!changing_lane) area_.reset();
    ++counters_.held_cycles;
    step_.trajectory = &trajectory_;
    step_.target_lane = obs.road.lane_at(trajectory_.points.back().y);
  } else {
    // The executing choice is dropped; the next cycle reasons again.
    track_trajectory = false;
    executing_ = false;
    has_trajectory_ = false;
    area_.reset();
    step_.target_lane = obs.ego.lane;
    command = emergency_command(obs, params_.emergency);
    if (params_.rss_brake_cap) command.acceleration = rss_capped_braking(obs, command.acceleration, params_.rss);
  }
  if (track_trajectory) {
    const planning::ControlCommand c =
        pursue_with_preview(ego_bicycle(obs), trajectory_, obs.time, params_.control_preview_share * obs.command_period, params_.pursuit);
    command = sim::EgoCommand::continuous(c.acceleration, c.steering);
  }
  if (params_.shield) {
    // brake at a_brake_min, but a stopped ego only holds (counted only if it changes the command)
    const double brake = without_reversing(-params_.rss.a_brake_min, obs.ego.speed, obs.command_period);
    if (rss_front_margin_after(obs, command.acceleration, obs.command_period, params_.rss) < params_.shield_margin &&
        command.acceleration > brake) {
      command.acceleration = brake;
      ++counters_.shield_cycles;
    }
  }
  // Whatever drove (tracking, the shield's braking, the emergency policy): a stopped ego stays stopped.
  command.acceleration = without_reversing(command.acceleration, obs.ego.speed, obs.command_period);
  counters_.cycle_ms.push_back(ms_since(cycle_start));
  return command;
}

}  // namespace lgl::agents
