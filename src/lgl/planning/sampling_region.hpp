// The region of end states a lattice planner samples in (a small OMPL-style "state sampler").
#pragma once

#include <functional>
#include <limits>
#include <vector>

#include "lgl/planning/frenet.hpp"
#include "lgl/planning/trajectory.hpp"

namespace lgl::planning {

/// An end-state candidate proposed by a region. Same fields as EndState.
using EndStateSample = EndState;

/// What a region may look at when it proposes candidates.
struct PlanningContext {
  FrenetState ego;            ///< the ego's Frenet state at plan time (t = 0)
  RoadGeometry road;          ///< lanes and lane width
  double max_accel = 6.0;     ///< largest longitudinal acceleration the planner accepts [m/s^2]
  double max_decel = 10.0;    ///< largest braking (positive) the planner accepts [m/s^2]
  double max_speed = std::numeric_limits<double>::infinity();  ///< speed the planner lets the ego
                                                               ///< accelerate up to [m/s]
};

/// Closed interval [lo, hi]; lo > hi means empty. Infinite ends are allowed.
struct Interval {
  double lo = -std::numeric_limits<double>::infinity();  ///< lower end
  double hi = std::numeric_limits<double>::infinity();   ///< upper end
  [[nodiscard]] bool empty() const { return !(lo <= hi); }
  [[nodiscard]] bool contains(double x) const { return lo <= x && x <= hi; }
};

/// The (t, s, l, v) set the planner samples end states from. Implementations must only propose
/// candidates for which `contains(c.t, c.s, c.l, c.v)` is true (for candidates with has_s = false,
/// `contains` is called with s = NaN and must ignore s, i.e. the region puts no bound on s).
class SamplingRegion {
 public:
  virtual ~SamplingRegion() = default;
  /// Clears `out` and appends the candidates. Implementations should not allocate once `out` has
  /// grown to its working size (the planner reuses the buffer between calls).
  virtual void sample(const PlanningContext& ctx, std::vector<EndStateSample>& out) const = 0;
  /// Membership of an end state. l is the Frenet l of the end state, v its speed ds/dt.
  [[nodiscard]] virtual bool contains(double t, double s, double l, double v) const = 0;

  /// Convenience: the candidates as a fresh vector (allocates; for tests and tools).
  [[nodiscard]] std::vector<EndStateSample> candidates(const PlanningContext& ctx) const {
    std::vector<EndStateSample> out;
    sample(ctx, out);
    return out;
  }
};

/// Evenly spaced grid: `count` values from lo to hi inclusive (count 1 gives lo).
struct Grid {
  double lo = 0.0;  ///< first value
  double hi = 0.0;  ///< last value
  int count = 1;    ///< number of values, >= 1
  [[nodiscard]] double at(int i) const { return count <= 1 ? lo : lo + (hi - lo) * i / (count - 1); }
};

/// Parameters of the plain Lattice baseline's default area: every lane centre, T and target speed on
/// grids, no bound on s (velocity keeping, quartic s(t)).
struct DefaultRegionParams {
  RoadGeometry road;                 ///< lanes to sample the centres of
  Grid t{1.0, 4.0, 4};               ///< manoeuvre durations T [s]: authors' SAMPLE_T_POINTS 1..4
  Grid v{0.0, 40.0, 9};              ///< target speeds [m/s]: authors' naive cruise range 0..40
  double tolerance = 1e-6;           ///< slack for contains() on t, l, v [s, m, m/s]
};

/// The plain Lattice baseline's area: lane centres x T grid x v grid, s free.
class DefaultRegion final : public SamplingRegion {
 public:
  explicit DefaultRegion(DefaultRegionParams params = {});
  void sample(const PlanningContext& ctx, std::vector<EndStateSample>& out) const override;
  [[nodiscard]] bool contains(double t, double s, double l, double v) const override;
  [[nodiscard]] const DefaultRegionParams& params() const { return params_; }

 private:
  DefaultRegionParams params_;
};

/// An S-L-T-V box: one lateral band, a T grid and a v grid, and for every (t, v) an s-interval from
/// a callback (an empty interval drops that cell). The target l is the band's centre (as in the
/// authors' planner). s is sampled at `s_count` evenly spaced values of the interval clipped to what
/// the ego can reach in t (from ctx.ego with ctx.max_accel / ctx.max_decel / ctx.max_speed, never
/// behind s0).
struct SltvBoxParams {
  Interval l_band{0.0, 4.0};         ///< lateral band [m]
  Grid t{1.0, 4.0, 4};               ///< T grid [s]: authors' SAMPLE_T_POINTS
  Grid v{15.0, 30.0, 4};             ///< target-speed grid [m/s]: authors' SAMPLE_V_POINTS
  int s_count = 7;                   ///< s samples per cell: authors' linspace(.., 7)
  double min_s_length = 0.0;         ///< drop cells whose clipped s-interval is shorter [m]
                                     ///< (the authors use 2.0, DISTANCE_TOLERANCE)
  std::function<Interval(double t, double v)> s_interval;  ///< allowed end s at (t, v) [m];
                                                           ///< empty callback = unbounded
  /// Also propose, per cell, the end s of velocity keeping (the quartic from the ego's s, ds/dt,
  /// d2s/dt2 to speed v with zero acceleration at t; as a quintic sample with that s it is the same
  /// polynomial) when it lies in the clipped interval. Why: with end s fixed on the grid only, a plan
  /// that starts at the ego's acceleration (0 when cruising) reaches the end s by accelerating late,
  /// and re-planned every cycle it never accelerates (seed 405 at density 1.0: 21.9 m/s for 30 s on an
  /// empty road, every plan ending at 30 m/s).
  bool velocity_keeping_sample = false;
};

/// Concrete S-L-T-V region from a lateral band, grids and an s-interval callback.
class SltvBoxRegion final : public SamplingRegion {
 public:
  explicit SltvBoxRegion(SltvBoxParams params);
  void sample(const PlanningContext& ctx, std::vector<EndStateSample>& out) const override;
  [[nodiscard]] bool contains(double t, double s, double l, double v) const override;
  [[nodiscard]] const SltvBoxParams& params() const { return params_; }

 private:
  SltvBoxParams params_;
};

/// The s the ego can reach at time t from `ego` with accelerations in [-max_decel, max_accel]
/// without reversing (speed floored at 0) and without accelerating beyond max_speed (an ego already
/// faster keeps its speed at most). Used to clip unbounded or long s-intervals.
[[nodiscard]] Interval reachable_s(const FrenetState& ego, double t, double max_accel,
                                   double max_decel,
                                   double max_speed = std::numeric_limits<double>::infinity());

}  // namespace lgl::planning
