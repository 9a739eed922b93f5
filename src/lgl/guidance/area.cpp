#include "lgl/guidance/area.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

#include <fmt/format.h>

#include "lgl/util/param_check.hpp"

namespace lgl::guidance {

void validate(const GuidanceParams& p) {
  for (auto [value, name] : {std::pair{p.t_min, "t_min"}, {p.t_max, "t_max"}, {p.v_min, "v_min"}, {p.v_max, "v_max"},
                             {p.lane_width, "lane_width"}, {p.lane_band_half_width, "lane_band_half_width"},
                             {p.reach_speed_min, "reach_speed_min"}, {p.reach_speed_max, "reach_speed_max"},
                             {p.min_width, "min_width"}})
    require_finite(value, "guidance.", name);
  if (p.t_min < 0.0 || !(p.t_min < p.t_max))
    throw std::invalid_argument(fmt::format("guidance: need 0 <= t_min < t_max, got t_min = {}, t_max = {}", p.t_min, p.t_max));
  if (p.v_min < 0.0 || !(p.v_min < p.v_max))
    throw std::invalid_argument(fmt::format("guidance: need 0 <= v_min < v_max, got v_min = {}, v_max = {}", p.v_min, p.v_max));
  if (!(p.lane_width > 0.0)) throw std::invalid_argument(fmt::format("guidance.lane_width must be > 0, got {}", p.lane_width));
  if (!(p.lane_band_half_width > 0.0) || p.lane_band_half_width > 0.5 * p.lane_width)
    throw std::invalid_argument(fmt::format("guidance.lane_band_half_width must be in (0, lane_width/2], got {}",
                                            p.lane_band_half_width));
  if (p.reach_speed_min > p.reach_speed_max)
    throw std::invalid_argument(fmt::format("guidance: reach_speed_min {} > reach_speed_max {}", p.reach_speed_min,
                                            p.reach_speed_max));
  require_non_negative(p.low_speed_margin, "guidance.low_speed_margin");
  validate(p.standoff, "guidance.standoff");
  require_non_negative(p.min_class_window, "guidance.min_class_window");
  if (p.min_width < 0.0) throw std::invalid_argument(fmt::format("guidance.min_width must be >= 0, got {}", p.min_width));
  require_finite(p.measure_dv, "guidance.", "measure_dv");
  // Over [0, v_max], not [v_min, v_max]: compute_area lowers v_min to 0 for a slow ego (review 31: a measure_dv
  // valid for 15..30 m/s made compute_area throw at 10 m/s).
  if (!(p.measure_dv > 0.0) || p.v_max / p.measure_dv > 10000.0)
    throw std::invalid_argument(fmt::format("guidance.measure_dv must be > 0 with at most 10000 nodes over [0, v_max], got {}",
                                            p.measure_dv));
}

void validate(const Standoff& s, std::string_view where) {
  require_non_negative(s.gap, where, ".gap");
  require_non_negative(s.stopped_speed, where, ".stopped_speed");
  if (!std::isfinite(s.blend_speed) || !(s.blend_speed > s.stopped_speed))
    throw std::invalid_argument(fmt::format("{}.blend_speed: must be finite and > stopped_speed, got {}", where, s.blend_speed));
}

double Standoff::share(double speed) const {
  if (speed <= stopped_speed) return 1.0;
  if (speed >= blend_speed) return 0.0;
  return (blend_speed - speed) / (blend_speed - stopped_speed);
}

double SBound::at(double tau, double v, const htsl::RssParams& rss_params) const {
  double term = 0.0;
  switch (rss) {
    case RssTerm::kNone: break;
    case RssTerm::kEgoBehind: term = std::max(min_gap, htsl::rss_distance(car_speed, v, rss_params)); break;
    case RssTerm::kEgoAhead: term = std::max(min_gap, htsl::rss_distance(v, car_speed, rss_params)); break;
  }
  return s_at_origin + speed * tau + rss_sign * (term + extra_gap);
}

GuidanceArea::GuidanceArea(int target_lane, double origin_time, std::vector<SBound> bounds,
                           const htsl::RssParams& rss, const GuidanceParams& params, bool speed_range_extended)
    : lane_(target_lane),
      origin_time_(origin_time),
      bounds_(std::move(bounds)),
      rss_(rss),
      params_(params),
      speed_range_extended_(speed_range_extended) {
  validate(params_);
  htsl::validate(rss_);
  if (target_lane < 0) throw std::invalid_argument(fmt::format("guidance: target lane {} is negative", target_lane));
  if (!std::isfinite(origin_time)) throw std::invalid_argument("guidance: origin_time must be finite");
  const double centre = target_lane * params_.lane_width;
  l_min_ = centre - params_.lane_band_half_width;
  l_max_ = centre + params_.lane_band_half_width;
  empty_ = true;
  for_each_speed_node(params_.v_min, params_.v_max, params_.measure_dv, [&](double v, double) {
    if (empty_ && feasible_times(v)) empty_ = false;
  });
}

SInterval GuidanceArea::interval(double tau, double v) const {
  const double inf = std::numeric_limits<double>::infinity();
  if (!(tau >= params_.t_min && tau <= params_.t_max && v >= params_.v_min && v <= params_.v_max)) return {inf, -inf};
  SInterval out{-inf, inf};
  for (const SBound& b : bounds_) {
    const double s = b.at(tau, v, rss_);
    if (b.side == SBound::Side::kUpper)
      out.hi = std::min(out.hi, s);
    else
      out.lo = std::max(out.lo, s);
  }
  return out;
}

bool GuidanceArea::contains(double tau, double s, double l, double v) const {
  if (!(l >= l_min_ && l <= l_max_)) return false;
  const SInterval iv = interval(tau, v);
  return !iv.empty() && s >= iv.lo && s <= iv.hi;
}

std::optional<SInterval> GuidanceArea::feasible_times(double v) const {
  if (!(v >= params_.v_min && v <= params_.v_max)) return std::nullopt;
  // width(tau) > min_width  <=>  for every (upper U, lower L): (U0 - L0 - min_width) + (mU - mL) tau > 0.
  double lo = params_.t_min;
  double hi = params_.t_max;
  bool lo_open = false;  // whether tau = lo itself is excluded
  bool hi_open = false;
  for (const SBound& u : bounds_) {
    if (u.side != SBound::Side::kUpper) continue;
    const double u0 = u.at(0.0, v, rss_);
    for (const SBound& l : bounds_) {
      if (l.side != SBound::Side::kLower) continue;
      const double c = u0 - l.at(0.0, v, rss_) - params_.min_width;
      const double m = u.speed - l.speed;
      if (m == 0.0) {
        if (!(c > 0.0)) return std::nullopt;
      } else if (m > 0.0) {  // tau > -c/m
        const double root = -c / m;
        if (root >= lo) {
          lo = root;
          lo_open = true;
        }
      } else {  // tau < -c/m
        const double root = -c / m;
        if (root <= hi) {
          hi = root;
          hi_open = true;
        }
      }
    }
  }
  if (lo < hi || (lo == hi && !lo_open && !hi_open)) return SInterval{lo, hi};
  return std::nullopt;
}

GuidanceArea compute_area(std::span<const htsl::Car> cars, std::span<const std::string> car_ids,
                          const htsl::LogicalState& s1, double origin_time, const htsl::RssParams& rss,
                          const GuidanceParams& params) {
  validate(params);
  htsl::validate(rss);
  const std::size_t n = car_ids.size();
  if (n == 0 || car_ids[0] != htsl::kEgo) throw std::invalid_argument("guidance: car_ids[0] must be 'ego'");
  if (s1.lane.size() != n || s1.dist.size() != n * n)
    throw std::invalid_argument(fmt::format("guidance: S1 has {} lanes and {} classes for {} cars", s1.lane.size(),
                                            s1.dist.size(), n));
  std::vector<const htsl::Car*> state(n, nullptr);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < i; ++j)
      if (car_ids[j] == car_ids[i]) throw std::invalid_argument(fmt::format("guidance: S1 names car '{}' twice", car_ids[i]));
    for (const htsl::Car& c : cars)
      if (c.id == car_ids[i]) {
        if (state[i]) throw std::invalid_argument(fmt::format("guidance: two observed cars have the id '{}'", c.id));
        state[i] = &c;
      }
    if (!state[i]) throw std::invalid_argument(fmt::format("guidance: S1 car '{}' is not among the observed cars", car_ids[i]));
    const htsl::Car& c = *state[i];
    if (!std::isfinite(c.s) || !std::isfinite(c.v) || !std::isfinite(c.length) || c.length <= 0.0 || c.v < 0.0)
      throw std::invalid_argument(
          fmt::format("guidance: car '{}': s must be finite, v finite and >= 0, length positive", c.id));
    if (s1.lane[i] < 0)
      throw std::invalid_argument(fmt::format("guidance: S1 puts car '{}' on lane {}", c.id, s1.lane[i]));
    for (std::size_t j = 0; j < i; ++j)
      if (s1.d(i, j) != -s1.d(j, i))
        throw std::invalid_argument(fmt::format("guidance: S1 has D({}, {}) = {} but D({}, {}) = {}", car_ids[i], car_ids[j],
                                                s1.d(i, j), car_ids[j], car_ids[i], s1.d(j, i)));
  }
  const htsl::Car& ego = *state[0];
  std::vector<SBound> bounds;
  bounds.reserve(2 * n + 2);
  using Side = SBound::Side;
  using Term = SBound::RssTerm;
  // The ego's reach: no reversing, no more than reach_speed_max.
  bounds.push_back({Side::kLower, ego.s, params.reach_speed_min, Term::kNone, 0.0, 0.0, std::string(htsl::kEgo), 0});
  bounds.push_back({Side::kUpper, ego.s, params.reach_speed_max, Term::kNone, 0.0, 0.0, std::string(htsl::kEgo), 0});
  const int target_lane = s1.lane[0];
  for (std::size_t i = 1; i < n; ++i) {
    const htsl::Car& c = *state[i];
    const int d = s1.d(i, 0);  // D(c, ego) in S1
    if (d < -2 || d > 2) throw std::invalid_argument(fmt::format("guidance: D({}, ego) = {} is outside -2..2", c.id, d));
    // A car counts as nearby on its observed lane or on its lane in S1 (a predicted cut: review 29).
    auto far = [&](int lane) { return std::abs(lane - ego.lane) > 1 && std::abs(lane - target_lane) > 1; };
    if (params.lane_scope == LaneScope::kNearbyLanes && far(c.lane) && far(s1.lane[i])) continue;
    const double len12 = 0.5 * (c.length + ego.length);
    auto add = [&](Side side, double offset, Term term, double sign) {
      bounds.push_back({side, c.s + offset, c.v, term, sign, c.v, c.id, d});
    };
    // D(c, ego) = d with loc = s_c(t) - s_ego(t) (spec Def. 2), solved for s_ego; boundaries closed; the
    // windows of classes ±1 at least min_class_window, class 2 behind a stopped car at the standoff.
    switch (d) {
      case 2:
        add(Side::kUpper, -len12, Term::kEgoBehind, -1.0);
        if (s1.lane[i] == target_lane)  // the car's lane in S1 (a predicted cut may move it)
          bounds.back().extra_gap = params.standoff.gap * params.standoff.share(c.v);
        break;
      case 1:
        add(Side::kUpper, -len12, Term::kNone, 0.0);
        add(Side::kLower, -len12, Term::kEgoBehind, -1.0);
        bounds.back().min_gap = params.min_class_window;  // a window even where the RSS distance is 0
        break;
      case 0:
        add(Side::kLower, -len12, Term::kNone, 0.0);
        add(Side::kUpper, len12, Term::kNone, 0.0);
        break;
      case -1:
        add(Side::kLower, len12, Term::kNone, 0.0);
        add(Side::kUpper, len12, Term::kEgoAhead, 1.0);
        bounds.back().min_gap = params.min_class_window;  // as for class 1
        break;
      case -2: add(Side::kLower, len12, Term::kEgoAhead, 1.0); break;
      default: break;  // unreachable: d was checked above
    }
  }
  GuidanceParams area_params = params;  // the speed range reaches down to a slow ego (see low_speed_margin)
  if (params.extend_to_slow_ego) area_params.v_min = std::min(params.v_min, std::max(0.0, ego.v - params.low_speed_margin));
  // Speeds down to 0 once a stopped car bounds the target lane so closely that the ego could not keep the
  // lowest speed of the range behind it until t_max: then it may have to stop. Not for a crash far ahead
  // (more lattice samples for nothing, and the range of the consistency measure would change).
  for (const SBound& b : bounds)  // only the bounds behind stopped cars have an extra gap
    if (b.extra_gap > 0.0 && b.at(params.t_max, area_params.v_min, rss) < ego.s + area_params.v_min * params.t_max)
      area_params.v_min = 0.0;
  return GuidanceArea(s1.lane[0], origin_time, std::move(bounds), rss, area_params, area_params.v_min < params.v_min);
}

}  // namespace lgl::guidance
