#include "lgl/planning/sampling_region.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "lgl/planning/polynomial.hpp"

namespace lgl::planning {
namespace {

void check_grid(const Grid& g, const char* what, bool positive) {
  if (!std::isfinite(g.lo) || !std::isfinite(g.hi) || g.count < 1)
    throw std::invalid_argument(std::string(what) + ": grid needs finite lo/hi and count >= 1");
  if (positive && (g.lo <= 0.0 || g.hi <= 0.0))
    throw std::invalid_argument(std::string(what) + ": durations must be > 0");
}

bool in_grid_hull(const Grid& g, double x, double tol) {
  const double lo = std::min(g.lo, g.hi), hi = std::max(g.lo, g.hi);
  return x >= lo - tol && x <= hi + tol;
}

}  // namespace

Interval reachable_s(const FrenetState& ego, double t, double max_accel, double max_decel,
                     double max_speed) {
  const double v0 = std::max(ego.s_d, 0.0);
  Interval r;
  r.hi = ego.s + v0 * t + 0.5 * max_accel * t * t;
  if (v0 >= max_speed) {
    r.hi = ego.s + v0 * t;
  } else if (max_accel > 0.0 && v0 + max_accel * t > max_speed) {
    // Accelerate to max_speed, then hold it.
    const double t_up = (max_speed - v0) / max_accel;
    r.hi = ego.s + v0 * t_up + 0.5 * max_accel * t_up * t_up + max_speed * (t - t_up);
  }
  if (max_decel <= 0.0) {
    r.lo = ego.s + v0 * t;
  } else if (v0 - max_decel * t >= 0.0) {
    r.lo = ego.s + v0 * t - 0.5 * max_decel * t * t;
  } else {
    r.lo = ego.s + v0 * v0 / (2 * max_decel);
  }
  r.lo = std::max(r.lo, ego.s);
  return r;
}

DefaultRegion::DefaultRegion(DefaultRegionParams params) : params_(params) {
  check_grid(params_.t, "DefaultRegionParams.t", true);
  check_grid(params_.v, "DefaultRegionParams.v", false);
  if (params_.road.lanes_count < 1 || !(params_.road.lane_width > 0.0))
    throw std::invalid_argument("DefaultRegionParams.road: need lanes_count >= 1, lane_width > 0");
}

void DefaultRegion::sample(const PlanningContext&, std::vector<EndStateSample>& out) const {
  out.clear();
  for (int lane = 0; lane < params_.road.lanes_count; ++lane) {
    const double l = params_.road.lane_center_l(lane);
    for (int i = 0; i < params_.t.count; ++i) {
      for (int j = 0; j < params_.v.count; ++j) {
        out.push_back(EndStateSample{params_.t.at(i), l, params_.v.at(j), false, 0.0});
      }
    }
  }
}

bool DefaultRegion::contains(double t, double /*s*/, double l, double v) const {
  const double tol = params_.tolerance;
  if (!in_grid_hull(params_.t, t, tol) || !in_grid_hull(params_.v, v, tol)) return false;
  for (int lane = 0; lane < params_.road.lanes_count; ++lane) {
    if (std::abs(l - params_.road.lane_center_l(lane)) <= tol) return true;
  }
  return false;
}

SltvBoxRegion::SltvBoxRegion(SltvBoxParams params) : params_(std::move(params)) {
  check_grid(params_.t, "SltvBoxParams.t", true);
  check_grid(params_.v, "SltvBoxParams.v", false);
  if (params_.s_count < 1) throw std::invalid_argument("SltvBoxParams.s_count: must be >= 1");
  if (std::isnan(params_.l_band.lo) || std::isnan(params_.l_band.hi))
    throw std::invalid_argument("SltvBoxParams.l_band: NaN bound");
}

void SltvBoxRegion::sample(const PlanningContext& ctx, std::vector<EndStateSample>& out) const {
  out.clear();
  if (params_.l_band.empty() || !std::isfinite(params_.l_band.lo) ||
      !std::isfinite(params_.l_band.hi))
    return;  // an unbounded band has no centre to aim at
  const double l = 0.5 * (params_.l_band.lo + params_.l_band.hi);
  for (int i = 0; i < params_.t.count; ++i) {
    const double t = params_.t.at(i);
    const Interval reach = reachable_s(ctx.ego, t, ctx.max_accel, ctx.max_decel, ctx.max_speed);
    for (int j = 0; j < params_.v.count; ++j) {
      const double v = params_.v.at(j);
      const Interval allowed = params_.s_interval ? params_.s_interval(t, v) : Interval{};
      if (allowed.empty()) continue;
      const Interval clipped{std::max(allowed.lo, reach.lo), std::min(allowed.hi, reach.hi)};
      if (clipped.empty() || clipped.hi - clipped.lo < params_.min_s_length) continue;
      if (params_.velocity_keeping_sample) {
        const double s_keep = quartic(ctx.ego.s, ctx.ego.s_d, ctx.ego.s_dd, v, 0.0, t).value(t);
        if (clipped.contains(s_keep)) out.push_back(EndStateSample{t, l, v, true, s_keep});
      }
      for (int k = 0; k < params_.s_count; ++k) {
        // The last sample is hi itself so rounding never leaves the interval.
        const double s = params_.s_count == 1         ? 0.5 * (clipped.lo + clipped.hi)
                         : k == params_.s_count - 1 ? clipped.hi
                                                    : clipped.lo + (clipped.hi - clipped.lo) * k /
                                                                       (params_.s_count - 1);
        out.push_back(EndStateSample{t, l, v, true, s});
      }
    }
  }
}

bool SltvBoxRegion::contains(double t, double s, double l, double v) const {
  constexpr double tol = 1e-9;
  if (!in_grid_hull(params_.t, t, tol) || !in_grid_hull(params_.v, v, tol)) return false;
  if (!params_.l_band.contains(l)) return false;
  if (std::isnan(s)) return !params_.s_interval;  // s free only if the region has no s bound
  const Interval allowed = params_.s_interval ? params_.s_interval(t, v) : Interval{};
  return allowed.contains(s);
}

}  // namespace lgl::planning
