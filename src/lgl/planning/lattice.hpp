// Frenet lattice planner (Werling et al. 2010 style; the paper's "Lattice") sampling end states in a region.
#pragma once

#include <limits>
#include <memory>
#include <span>
#include <vector>

#include "lgl/planning/frenet.hpp"
#include "lgl/planning/polynomial.hpp"
#include "lgl/planning/sampling_region.hpp"
#include "lgl/planning/trajectory.hpp"

namespace lgl::planning {

/// Cost weights. Total = speed*C_speed + progress*C_progress + lat_offset*C_lat + jerk_lat*J_lat +
/// jerk_lon*J_lon + time*T + consistency*C_cons (terms defined in docs/planning.md). Sources:
/// speed/progress/lat_offset and their shapes are the authors' final prototype (commit c8fd905:
/// 20*C_lon_obj with C_lon_obj = (1*C_speed + 10*C_dist)/11, and 5*C_lat_offset); jerk, time and
/// consistency are Werling-style terms the authors weight 0 or lack, set small here (documented).
struct LatticeCostWeights {
  double target_speed = 30.0;          ///< desired speed [m/s] (paper: 30 m/s)
  double speed = 20.0 / 11.0;          ///< on C_speed [1/(m/s)]: authors 20 * 1/11
  double progress = 200.0 / 11.0;      ///< on C_progress = 1/(1 + s(T) - s0) [m]: authors 20 * 10/11
  double lat_offset = 5.0;             ///< on C_lat [-]: authors W_LAT_OFFSET
  double lat_offset_scale = 3.0;       ///< offsets are divided by this in C_lat [m]: authors l/3
  double opposite_side_factor = 10.0;  ///< C_lat weight where the offset flips sign: authors 10
  double jerk_lat = 1e-3;              ///< on integral of lateral jerk^2 over [0, T] [s^5/m^2]
  double jerk_lon = 1e-3;              ///< on integral of longitudinal jerk^2 over [0, T] [s^5/m^2]
  double time = 0.1;                   ///< on the manoeuvre duration T [1/s]
  double consistency = 0.1;            ///< on the mean distance to the previous trajectory [1/m]
};

/// Planner parameters (SI units). Defaults: HighwayEnv car (5 m x 2 m), the authors' collision
/// buffers (box inflated to 7 m x 4 m) and declared limits, curvature limit from steering pi/4.
struct LatticeParams {
  double dt = 0.1;                 ///< sampling step of trajectories [s] (authors: 0.2)
  double horizon = 4.0;            ///< every trajectory is sampled to max(T, horizon), holding the end
                                   ///< speed and l after T [s]
  double ego_length = 5.0;         ///< ego length [m]
  double ego_width = 2.0;          ///< ego width [m]
  double margin_lon = 1.0;         ///< safety margin added to each end of the ego box [m]
  double margin_lat = 1.0;         ///< safety margin added to each side of the ego box [m]
  double speed_max = 40.0;         ///< hard speed limit [m/s] (authors' SPEED_MAX)
  /// Speed cap (docs/planning.md "Speed cap"): every point's speed must stay <= max(speed_cap +
  /// speed_cap_tolerance, v0 - speed_cap_decel * t), v0 = the ego's speed at plan time, so a plan
  /// never drives faster than the target speed, and one that starts above it slows down at least at
  /// speed_cap_decel. Why: with an s-target at the far end of the area, the progress cost chose
  /// quintics that overshot the 30 m/s end speed (historical probe, seed 1: 617 of 794 plans above
  /// 30.5 m/s, ego up to 38.6 m/s; see docs/planning.md). The s samples are clipped to what the cap lets the ego reach (reachable_s).
  /// Infinity turns it off.
  double speed_cap = 30.0;            ///< [m/s]: the paper's target speed (= cost.target_speed)
  double speed_cap_tolerance = 0.5;   ///< [m/s]: room for the quintic's approach to the cap
  double speed_cap_decel = 1.0;       ///< [m/s^2]: how fast the bound falls from an initial speed above the cap
  double accel_max = 6.0;          ///< hard tangential acceleration limit [m/s^2] (authors' ACC_MAX)
  double decel_max = 10.0;         ///< hard braking limit, positive [m/s^2] (authors' ACC_MIN = -10)
  double curvature_max = 0.1789;   ///< hard |curvature| limit [1/m]: 2 sin(atan(tan(pi/4)/2)) / 5
  /// [m/s]: the curvature of the motion is checked above this speed; a candidate that starts or ends at or
  /// below it plans l as a quintic in s (low-speed mode, docs/planning.md), whose path curvature is
  /// checked at every point.
  double curvature_min_speed = 1.0;
  double lateral_accel_max = 8.0;  ///< hard |speed^2 * curvature| limit [m/s^2]; not in the authors'
                                   ///< code (their only filters are collision and road), a
                                   ///< tyre-friction-like bound that rules out 1 s lane changes
  bool check_road = true;          ///< reject trajectories whose centre leaves l in [0, road width]
  LatticeCostWeights cost;         ///< cost weights
};

/// Outcome of one planning call.
enum class PlanStatus {
  kOk,             ///< a trajectory was found
  kNoCandidate,    ///< the region proposed no end state
  kAllInfeasible,  ///< every candidate broke a hard limit (speed, acceleration, curvature, road)
  kAllColliding,   ///< every feasible candidate collides with a predicted obstacle
  kAllRejected,    ///< the validator rejected every collision-free candidate, or max_validated of them
};

/// A short reason text for a status ("ok", "no candidate in region", ...).
[[nodiscard]] const char* to_string(PlanStatus status);

/// Counts of one planning call.
struct PlanStats {
  int candidates = 0;   ///< end states proposed by the region
  int infeasible = 0;   ///< candidates rejected by a hard limit
  int collision_checked = 0;  ///< feasible candidates checked for collision (cheapest first)
  int colliding = 0;    ///< of those, the ones that collide
  int rejected = 0;     ///< collision-free candidates the request's validator rejected (cheapest first)
};

struct PlanResult {
  PlanStatus status = PlanStatus::kNoCandidate;  ///< outcome
  PlanStats stats;                               ///< counts
  [[nodiscard]] bool ok() const { return status == PlanStatus::kOk; }
  [[nodiscard]] const char* reason() const { return to_string(status); }
};

/// A caller's rule for a whole trajectory, beyond the planner's limits and its collision check (as OMPL's
/// StateValidityChecker is for states): the planner returns the cheapest candidate it accepts. Why: a rule
/// that depends on the whole way (e.g. keeping a distance at every point) cannot be a region of end states,
/// and re-planning with a rejected end state removed re-builds every candidate each time.
class TrajectoryValidator {
 public:
  virtual ~TrajectoryValidator() = default;
  /// True if the trajectory is acceptable. `points` are a candidate's samples, the first at the plan's
  /// start state (times from plan time [s]); the span is valid during the call only.
  [[nodiscard]] virtual bool valid(std::span<const TrajectoryPoint> points) const = 0;
};

/// Inputs of one planning call.
struct PlanRequest {
  CartesianState ego;                    ///< ego motion state at plan time (see motion_state())
  const SamplingRegion* region = nullptr;  ///< where to sample end states (required)
  std::span<const Obstacle> obstacles;   ///< other cars, predicted at constant speed
  const Trajectory* previous = nullptr;  ///< last plan, for the consistency cost (optional)
  double t_now = 0.0;                    ///< absolute plan time; becomes Trajectory::t0 [s]
  const TrajectoryValidator* validator = nullptr;  ///< extra rule for collision-free candidates (optional)
  /// The validator judges at most this many candidates (the cheapest collision-free ones); if it rejects them
  /// all the plan fails (kAllRejected). A budget on the validator's work, and a way to fall back rather than
  /// accept an expensive plan.
  int max_validated = std::numeric_limits<int>::max();
};

/// An obstacle prepared for constant-speed prediction: velocity and heading cos/sin precomputed.
struct PredictedObstacle {
  double x, y, vx, vy, c, s, length, width;  ///< [m], [m], [m/s], [m/s], cos, sin, [m], [m]
  explicit PredictedObstacle(const Obstacle& o);
};

/// Lattice planner with buffers reused between calls: no allocation once warmed up (checked by
/// LatticeAllocation.WarmCallsDoNotAllocate), except if a region proposes more candidates than
/// ever before. Not thread-safe; one instance per thread.
class LatticePlanner {
 public:
  /// `reference` defaults to highway_reference_line(road.lane_width).
  explicit LatticePlanner(LatticeParams params = {}, RoadGeometry road = {},
                          std::shared_ptr<const ReferenceLine> reference = nullptr);

  /// Plans; on success writes the best trajectory into `out` (reusing its capacity), otherwise
  /// leaves `out.points` empty. Throws std::invalid_argument if the request has no region or a
  /// non-finite ego state.
  PlanResult plan(const PlanRequest& request, Trajectory& out);

  /// True if the ego box (inflated by the margins) at any point of `trajectory` overlaps an obstacle
  /// predicted at constant speed to the point's time: the planner's own check, e.g. for a trajectory
  /// kept from an earlier cycle. Reuses the planner's buffers (no allocation once warmed up).
  [[nodiscard]] bool trajectory_collides(const Trajectory& trajectory, std::span<const Obstacle> obstacles);

  [[nodiscard]] const LatticeParams& params() const { return params_; }
  [[nodiscard]] const RoadGeometry& road() const { return road_; }
  [[nodiscard]] const ReferenceLine& reference() const { return *reference_; }

 private:
  struct Candidate {
    EndState end;
    double cost = 0.0;  // set only for feasible candidates
    int n_points = 0;
  };
  // What every candidate of one call shares: the start state and what derives from it alone.
  struct CycleStart {
    FrenetState f0;
    double l_ref = 0.0;  // centre of the ego's current lane [m]
    double dl0 = 0.0;    // f0.l - l_ref [m]
    double v0 = 0.0;     // speed at plan time [m/s]
  };
  // The previous trajectory at the sample times t_now + k dt (the same for every candidate).
  struct PreviousSample {
    double x = 0.0, y = 0.0;  // [m]
    bool valid = false;  // false where the previous trajectory does not cover that time
  };

  // Fills pts[0..n) for the candidate and returns feasibility; computes its cost if feasible
  // (an infeasible candidate stops at its first violation: its points and cost are never used).
  bool build(const CycleStart& start, Candidate& cand, TrajectoryPoint* pts) const;
  bool collides(const TrajectoryPoint* pts, int n) const;

  LatticeParams params_;
  RoadGeometry road_;
  std::shared_ptr<const ReferenceLine> reference_;
  std::vector<EndStateSample> samples_;
  std::vector<Candidate> candidates_;
  std::vector<TrajectoryPoint> points_;
  std::vector<int> order_;
  std::vector<PredictedObstacle> obstacles_;
  std::vector<PreviousSample> previous_;  // empty when the consistency cost is off this call
};

}  // namespace lgl::planning
