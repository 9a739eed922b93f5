// The S-L-T-V guidance area (paper IV-C): where the ego may be when it realises a next logical snapshot S1.
#pragma once

#include <cmath>

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "lgl/htsl/model.hpp"

namespace lgl::guidance {

/// Which cars of S1 bound the ego's s.
enum class LaneScope : std::uint8_t {
  kAllLanes,    ///< every car, whatever its lane: the class semantics is lane-independent (spec)
  kNearbyLanes, ///< only cars on a lane within one of the ego's current or target lane (the
                ///< prototype's own-and-adjacent-lanes set, widened to cover a lane change)
};

/// Room kept behind a stopped car, shared by the guidance area and the emergency policy: `gap` behind a
/// car at stopped_speed or slower (a stopped IDM car jitters by +-0.2 m/s), falling linearly to 0 at
/// blend_speed, so that it grows while a leader brakes to a stop.
struct Standoff {
  double gap = 25.0;           ///< bumper to bumper [m], >= 0
  double stopped_speed = 1.0;  ///< [m/s], >= 0
  double blend_speed = 5.0;    ///< [m/s], > stopped_speed
  /// How "stopped" a car at `speed` [m/s] is: 1 up to stopped_speed, 0 from blend_speed, linear between.
  [[nodiscard]] double share(double speed) const;
};

/// Throws std::invalid_argument naming `<where>.gap` etc. unless gap and stopped_speed are finite and >= 0
/// and blend_speed is finite and > stopped_speed.
void validate(const Standoff& standoff, std::string_view where);

/// Extent and resolution of the guidance area. Defaults: the time and speed ranges of the authors'
/// lattice samples (t in {1..4} s, v in {15..30} m/s), their 4 m lanes and +-0.5 m lateral band; the
/// ego's reach speeds are documented choices (0 = no reversing, 40 m/s = the prototype's SPEED_MAX).
struct GuidanceParams {
  double t_min = 1.0;              ///< earliest time after the observation covered by the area [s]
  double t_max = 4.0;              ///< latest time after the observation covered by the area [s]
  double v_min = 15.0;             ///< lowest ego target speed [m/s]
  double v_max = 30.0;             ///< highest ego target speed [m/s]
  /// With extend_to_slow_ego, an ego slower than v_min + low_speed_margin gets target speeds from
  /// max(0, v_ego - low_speed_margin) instead of v_min. Why: with 15..30 m/s only, an ego that slowed
  /// down behind a stopped car (a crash) finds every area empty (the RSS distance to it at 15 m/s is
  /// ~25 m) and can never leave; at highway speeds the range is the paper's (but see `standoff`).
  bool extend_to_slow_ego = true;
  double low_speed_margin = 5.0;   ///< [m/s]
  /// Room kept behind a stopped car ahead on the target lane in class 2 (a crash, the end of a queue), on
  /// top of its RSS distance at the end speed (0.05 m at a standstill), and the speeds reach down to 0
  /// once the ego could not keep the range's lowest speed behind such a car until t_max. Why: a lane
  /// change from a standstill needs 13-16 m of room (the curvature limit and R0 on the way); an ego that
  /// stopped closer could never leave. On top of: the RSS distance is the room braking from the end speed
  /// needs, so every end state can still stop at the standoff (docs/guidance.md, docs/agents.md "Standoff
  /// behind stopped cars"). gap 0: off.
  Standoff standoff;
  /// The s-window of class -1 (ahead of a car, within its RSS distance) and of class 1 (behind one) is at
  /// least this long [m] (bumper gaps 0..min_class_window). Why: Def. 2's window is the RSS distance,
  /// which is 0 when the ego is about 1 m/s faster than the car behind it (class -1) or slower than the
  /// car ahead (class 1); a scenario's step through such a class then had no area, so an ego passing a
  /// slower car crawled or escorted it on fallbacks (docs/guidance.md). With a window the step may end in
  /// the next class (-2 or 2), which only widens the gap. 0: Def. 2 exactly.
  double min_class_window = 10.0;
  double lane_width = 4.0;         ///< lane width; lane k's centre is at l = k * lane_width [m]
  double lane_band_half_width = 0.5;  ///< half width of the L band around the target lane centre [m]
  double reach_speed_min = 0.0;    ///< the ego's s at time t is >= s_ego + reach_speed_min * t [m/s]
  double reach_speed_max = 40.0;   ///< the ego's s at time t is <= s_ego + reach_speed_max * t [m/s]
  double min_width = 1e-6;         ///< an s-interval counts as non-empty only if longer than this [m]
  LaneScope lane_scope = LaneScope::kAllLanes;  ///< which cars constrain (docs/guidance.md)
  /// Spacing of the speed nodes of the measure and the emptiness test [m/s]: every multiple of it in the
  /// speed range, plus the range's ends (for_each_speed_node); the time axis is integrated exactly. One grid
  /// for every area: nodes spread over each pair's own range made the measure of one set depend on the area
  /// it was measured with (review 29: a subset measured 7.47 against its superset's 2.44).
  double measure_dv = 1.0;
};

/// Calls fn(v, w) for the speed nodes over [v_lo, v_hi] (v_lo < v_hi) and their trapezoid weights w [m/s]:
/// v_lo, every multiple of dv strictly between, and v_hi. For the paper's 15..30 m/s and dv = 1: 15, 16, .., 30.
/// Without a usable dv (not finite and > 0) only the two ends; past the range where multiples of dv are
/// representable (v / dv beyond 2^52) the next multiple is skipped to v_hi, so that it always ends.
template <class Fn>
void for_each_speed_node(double v_lo, double v_hi, double dv, Fn&& fn) {
  double prev = v_lo, cur = v_lo;
  const bool grid = dv > 0.0 && std::isfinite(dv);
  auto next_after = [&](double v) {
    if (!grid) return v_hi;
    double n = (std::floor(v / dv) + 1.0) * dv;
    if (!(n > v)) n = (std::floor(v / dv) + 2.0) * dv;  // rounding
    return n > v && n < v_hi ? n : v_hi;
  };
  for (;;) {
    const double next = cur < v_hi ? next_after(cur) : cur;
    fn(cur, 0.5 * ((cur - prev) + (next - cur)));
    if (!(cur < v_hi)) return;
    prev = cur;
    cur = next;
  }
}

/// Throws std::invalid_argument naming the field when a parameter is not finite or out of range
/// (t_min >= 0, t_min < t_max, 0 <= v_min < v_max, low_speed_margin and min_class_window >= 0, the
/// standoff (validate(Standoff)), lane_width > 0,
/// 0 < lane_band_half_width <= lane_width / 2, reach_speed_min <= reach_speed_max, min_width >= 0,
/// measure_dv > 0 with at most 10,000 nodes over [0, v_max]: a slow ego's areas reach down to 0).
void validate(const GuidanceParams& params);

/// A closed interval of the ego's longitudinal position [m]; empty when lo > hi.
struct SInterval {
  double lo = 0.0;  ///< [m]
  double hi = 0.0;  ///< [m]
  bool empty() const { return !(lo <= hi); }
  double length() const { return empty() ? 0.0 : hi - lo; }
};

/// One bound on the ego's s as a function of time tau after the observation and target speed v:
///   s_bound(tau, v) = s_at_origin + speed * tau + rss_sign * (rss_term(v) + extra_gap)
/// where rss_term is max(min_gap, rss(front = car at car_speed, rear = ego at v)) (kEgoBehind),
/// max(min_gap, rss(front = ego at v, rear = car at car_speed)) (kEgoAhead) or 0 (kNone).
struct SBound {
  enum class Side : std::uint8_t { kUpper, kLower };
  enum class RssTerm : std::uint8_t { kNone, kEgoBehind, kEgoAhead };
  Side side = Side::kUpper;
  double s_at_origin = 0.0;  ///< bound at tau = 0 without the RSS term [m]
  double speed = 0.0;        ///< slope in tau: the constraining car's speed (or the reach speed) [m/s]
  RssTerm rss = RssTerm::kNone;
  double rss_sign = 0.0;     ///< -1 for bounds behind a car, +1 for bounds ahead of it (e.g. the class 1
                             ///< window's lower bound has -1)
  double car_speed = 0.0;    ///< the constraining car's speed used in the RSS term [m/s]
  std::string car;           ///< id of the constraining car, "ego" for the reach bounds
  int cls = 0;               ///< D(car, ego) in S1 (0 for the reach bounds)
  double min_gap = 0.0;      ///< the RSS term is at least this [m] (min_class_window)
  double extra_gap = 0.0;    ///< added to the RSS term [m]: the standoff behind a stopped car, so that an
                             ///< end state can still brake to a stop at the standoff, not only before the car

  /// The bound at time tau [s] for ego target speed v [m/s], in [m].
  double at(double tau, double v, const htsl::RssParams& rss_params) const;
};

/// The guidance area of one candidate S1: the L band of the ego's target lane and, for every
/// (tau, v) in [t_min, t_max] x [v_min, v_max], the closed s-interval allowed by every constraining
/// car's class in S1 (cars predicted at constant speed; classes ±1 widened to min_class_window, class 2
/// behind a stopped car with the standoff on top and, near one, speeds from 0, GuidanceParams) and by the
/// ego's reach.
/// Times tau are relative to the observation; origin_time() places the area on the absolute clock
/// so that areas computed in different cycles can be intersected.
class GuidanceArea {
 public:
  /// `speed_range_extended`: params.v_min was lowered, for a slow ego (extend_to_slow_ego) or to 0 behind a
  /// near stopped car (standoff) (compute_area).
  GuidanceArea(int target_lane, double origin_time, std::vector<SBound> bounds, const htsl::RssParams& rss,
               const GuidanceParams& params, bool speed_range_extended = false);

  int lane() const { return lane_; }
  double l_min() const { return l_min_; }  ///< [m]
  double l_max() const { return l_max_; }  ///< [m]
  double l_center() const { return 0.5 * (l_min_ + l_max_); }  ///< [m]
  double origin_time() const { return origin_time_; }  ///< absolute time of the observation [s]
  const GuidanceParams& params() const { return params_; }
  const htsl::RssParams& rss_params() const { return rss_; }
  const std::vector<SBound>& bounds() const { return bounds_; }
  /// True if params().v_min is below the configured one: the ego was slow (extend_to_slow_ego) or a stopped
  /// car was near on the target lane (standoff).
  bool speed_range_extended() const { return speed_range_extended_; }

  /// The exact s-interval at time tau [s] after the observation for target speed v [m/s]
  /// (max of the lower bounds, min of the upper bounds). Empty outside the (t, v) range.
  SInterval interval(double tau, double v) const;

  /// True iff (tau, s, l, v) lies in the closed area: tau in [t_min, t_max], v in [v_min, v_max],
  /// l in the L band and s in interval(tau, v).
  bool contains(double tau, double s, double l, double v) const;

  /// The exact open range of tau in [t_min, t_max] where interval(tau, v) is longer than min_width,
  /// or std::nullopt if there is none. Each bound is linear in tau for fixed v, so this is the
  /// intersection of one half-line per (upper, lower) pair.
  std::optional<SInterval> feasible_times(double v) const;

  /// True iff no speed node of the measure grid has a feasible time: the candidate is discarded.
  /// A non-empty area has a positive measure().
  bool empty() const { return empty_; }

 private:
  int lane_;
  double origin_time_;  // absolute time of t = 0 [s]
  double l_min_;        // lateral band [m]
  double l_max_;        // [m]
  std::vector<SBound> bounds_;
  htsl::RssParams rss_;
  GuidanceParams params_;
  bool empty_ = true;
  bool speed_range_extended_ = false;
};

/// The guidance area of a candidate next snapshot `s1` over the cars `car_ids` (car_ids[0] == "ego",
/// the order of s1's rows), with the continuous state of those cars taken from `cars` (looked up by
/// id; extra cars are ignored) at absolute time `origin_time` [s]. With the default
/// LaneScope::kAllLanes every car of S1 constrains the ego's s, whatever its lane (the class
/// semantics is lane-independent); kNearbyLanes keeps only cars near the ego's current or target lane.
/// The speed range is [v_min, v_max], with a lower start for a slow ego (extend_to_slow_ego) and from 0
/// behind a near stopped car on the target lane (standoff); the area's
/// params() holds the range used and speed_range_extended() says whether it was lowered. Throws std::invalid_argument
/// when a car id is unknown, car_ids[0] is not the ego, s1's size does not match car_ids, the target
/// lane is negative, a car state is not finite or a parameter is invalid.
GuidanceArea compute_area(std::span<const htsl::Car> cars, std::span<const std::string> car_ids,
                          const htsl::LogicalState& s1, double origin_time, const htsl::RssParams& rss,
                          const GuidanceParams& params = {});

}  // namespace lgl::guidance
