#include "lgl/planning/lattice.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

#include "lgl/planning/geometry.hpp"
#include "lgl/util/param_check.hpp"

namespace lgl::planning {

const char* to_string(PlanStatus status) {
  switch (status) {
    case PlanStatus::kOk: return "ok";
    case PlanStatus::kNoCandidate: return "no candidate in region";
    case PlanStatus::kAllInfeasible: return "all candidates infeasible (speed/acceleration/curvature/road limits)";
    case PlanStatus::kAllColliding: return "all feasible candidates collide";
    case PlanStatus::kAllRejected: return "the validator rejected every collision-free candidate it judged (all, or its budget max_validated)";
  }
  return "unknown";
}

namespace {

int points_for(double T, const LatticeParams& p) {
  return static_cast<int>(std::ceil(std::max(T, p.horizon) / p.dt - 1e-9)) + 1;
}

// The ego box (inflated by the margins) at point q overlaps obstacle o predicted to q's time.
bool point_collides(const TrajectoryPoint& q, double cos_q, double sin_q, double box_length,
                    double box_width, const PredictedObstacle& o) {
  const OrientedBox ego{q.x, q.y, q.heading, box_length, box_width};
  const OrientedBox ob{o.x + o.vx * q.t, o.y + o.vy * q.t, 0.0, o.length, o.width};
  return boxes_overlap(ego, cos_q, sin_q, ob, o.c, o.s);
}

// The one collision test of plan() and of trajectory_collides(): some point of pts[0..n) collides.
bool any_point_collides(const TrajectoryPoint* pts, std::size_t n, std::span<const PredictedObstacle> obstacles,
                        const LatticeParams& p) {
  if (obstacles.empty()) return false;
  const double L = p.ego_length + 2 * p.margin_lon;
  const double W = p.ego_width + 2 * p.margin_lat;
  for (std::size_t k = 0; k < n; ++k) {
    const TrajectoryPoint& q = pts[k];
    const double ce = std::cos(q.heading), se = std::sin(q.heading);
    for (const PredictedObstacle& o : obstacles)
      if (point_collides(q, ce, se, L, W, o)) return true;
  }
  return false;
}

// Position of `prev` at absolute time t_abs by linear interpolation; false outside its span.
// `hint` is a monotone cursor into prev.points (queries come in increasing time).
bool previous_at(const Trajectory& prev, double t_abs, std::size_t& hint, double& x, double& y) {
  const auto& pts = prev.points;
  if (pts.size() < 2) return false;
  const double t = t_abs - prev.t0;
  if (t < pts.front().t || t > pts.back().t) return false;
  while (hint + 2 < pts.size() && pts[hint + 1].t < t) ++hint;
  const auto& a = pts[hint];
  const auto& b = pts[hint + 1];
  const double span = b.t - a.t;
  const double u = span > 0 ? std::clamp((t - a.t) / span, 0.0, 1.0) : 0.0;
  x = a.x + u * (b.x - a.x);
  y = a.y + u * (b.y - a.y);
  return true;
}

void validate(const LatticeParams& p) {
  for (auto [value, name] : {std::pair{p.dt, "dt"}, {p.ego_length, "ego_length"}, {p.ego_width, "ego_width"},
                             {p.speed_max, "speed_max"}, {p.accel_max, "accel_max"}, {p.decel_max, "decel_max"},
                             {p.curvature_max, "curvature_max"}, {p.lateral_accel_max, "lateral_accel_max"}})
    require_positive(value, "LatticeParams.", name);
  if (std::isnan(p.speed_cap) || !(p.speed_cap > 0.0))
    throw std::invalid_argument("LatticeParams.speed_cap: must be > 0 (infinity: no cap)");
  for (auto [value, name] : {std::pair{p.speed_cap_tolerance, "speed_cap_tolerance"},
                             {p.speed_cap_decel, "speed_cap_decel"}, {p.horizon, "horizon"},
                             {p.margin_lon, "margin_lon"}, {p.margin_lat, "margin_lat"}})
    require_non_negative(value, "LatticeParams.", name);
}

}  // namespace

PredictedObstacle::PredictedObstacle(const Obstacle& o)
    : x(o.x), y(o.y), c(std::cos(o.heading)), s(std::sin(o.heading)), length(o.length), width(o.width) {
  vx = o.speed * c;
  vy = o.speed * s;
}

LatticePlanner::LatticePlanner(LatticeParams params, RoadGeometry road,
                               std::shared_ptr<const ReferenceLine> reference)
    : params_(params), road_(road), reference_(std::move(reference)) {
  validate(params_);
  if (road_.lanes_count < 1 || !(road_.lane_width > 0.0))
    throw std::invalid_argument("LatticePlanner: road needs lanes_count >= 1 and lane_width > 0");
  if (!reference_)
    reference_ = std::make_shared<StraightReferenceLine>(highway_reference_line(road_.lane_width));
  // Typical working size: the default region's 144 candidates at the 4 s horizon.
  samples_.reserve(256);
  candidates_.reserve(256);
  order_.reserve(256);
  obstacles_.reserve(64);
  const auto horizon_points = static_cast<std::size_t>(points_for(params_.horizon, params_));
  points_.reserve(256 * horizon_points);
  previous_.reserve(horizon_points);
}

bool LatticePlanner::build(const CycleStart& start, Candidate& cand, TrajectoryPoint* pts) const {
  const FrenetState& f0 = start.f0;
  const EndState& e = cand.end;
  const double T = e.t;
  const LatticeParams& p = params_;
  const LatticeCostWeights& w = p.cost;
  // A duration shorter than the sampling step has no sample inside the manoeuvre, so no limit could
  // be checked (a 4 m lateral jump in 0.05 s sampled as two points at rest, review 24).
  if (T < p.dt - 1e-9) return false;
  const Polynomial lon = e.has_s ? quintic(f0.s, f0.s_d, f0.s_dd, e.s, e.v, 0.0, T)
                                 : quartic(f0.s, f0.s_d, f0.s_dd, e.v, 0.0, T);
  const double sT = lon.value(T), sdT = lon.d1(T);
  // Low-speed mode (LatticeParams::curvature_min_speed): a candidate that starts or ends that slowly has
  // its lateral profile as a quintic in s over the path driven, l = L(s - s0), not in time. From rest a
  // quintic in time starts like s(t), as t^3, so the car would move off at an angle (sideways, if s stays):
  // a path no car can drive (review 24). In s the path's curvature L'' / (1 + L'^2)^1.5 is defined at any
  // speed and is checked at every point.
  const bool low_speed = std::min(start.v0, e.v) <= p.curvature_min_speed;
  const double path_length = sT - f0.s;  // [m]
  if (low_speed && !(path_length > 1e-6) && std::abs(e.l - f0.l) > 1e-6) return false;  // sideways
  const double path_span = std::max(path_length, 1e-6);  // the s-span of l(s) [m]
  const double slope0 = f0.s_d > 1e-3 ? f0.l_d / f0.s_d : 0.0;  // dl/ds now
  const Polynomial lat = low_speed ? quintic(f0.l, slope0, 0.0, e.l, 0.0, 0.0, path_span)
                                   : quintic(f0.l, f0.l_d, f0.l_dd, e.l, 0.0, 0.0, T);
  const double lT = low_speed ? e.l : lat.value(T);

  const double l_ref = start.l_ref, dl0 = start.dl0;

  // The speed cap (LatticeParams::speed_cap): cap + tolerance, or, from an initial speed above
  // that, a bound falling from v0 at speed_cap_decel. The tolerance is not added to v0: re-planning
  // every cycle from the speed reached would otherwise ratchet it up by the tolerance each cycle.
  const auto speed_bound = [&](double t) {
    return std::max(p.speed_cap + p.speed_cap_tolerance, start.v0 - p.speed_cap_decel * t);
  };

  double speed_num = 0.0, speed_den = 1e-6, lat_num = 0.0, lat_den = 1e-6;
  double cons_sum = 0.0;
  int cons_n = 0;
  const bool consistency = !previous_.empty();
  const int n = cand.n_points;
  for (int k = 0; k < n; ++k) {
    const double t = k * p.dt;
    FrenetState f;
    double path_curvature = 0.0;  // low-speed mode: of l(s) [1/m]
    if (t <= T && low_speed) {
      const double sv = lon.value(t), sd = lon.d1(t), sdd = lon.d2(t);
      const double sigma = std::clamp(sv - f0.s, 0.0, std::max(path_length, 0.0));
      const double l1 = lat.d1(sigma), l2 = lat.d2(sigma);
      f = FrenetState{sv, sd, sdd, lat.value(sigma), l1 * sd, l2 * sd * sd + l1 * sdd};
      path_curvature = l2 / std::pow(1.0 + l1 * l1, 1.5);
    } else if (t <= T) {
      f = FrenetState{lon.value(t), lon.d1(t), lon.d2(t), lat.value(t), lat.d1(t), lat.d2(t)};
    } else {
      f = FrenetState{sT + sdT * (t - T), sdT, 0.0, lT, 0.0, 0.0};
    }
    const CartesianState c = reference_->to_cartesian(f);
    TrajectoryPoint& q = pts[k];
    q = TrajectoryPoint{t, c.x, c.y, c.heading, c.speed, c.acceleration, c.curvature, f.s, f.l};

    // Point 0 is the ego's state now, not a choice of the planner: a start just outside a limit (e.g.
    // the tracker's acceleration above accel_max) must not make every candidate infeasible.
    if (k > 0 && (f.s_d < -1e-6 || c.speed > p.speed_max || c.speed > speed_bound(t) ||
                  c.acceleration > p.accel_max ||
                  c.acceleration < -p.decel_max ||
                  (c.speed > p.curvature_min_speed && std::abs(c.curvature) > p.curvature_max) ||
                  std::abs(path_curvature) > p.curvature_max ||
                  std::abs(c.curvature) * c.speed * c.speed > p.lateral_accel_max ||
                  (p.check_road && (f.l < 0.0 || f.l > road_.width())))) {
      return false;
    }
    if (t <= T + 1e-9) {
      const double t2 = t * t;
      speed_num += std::abs(f.s_d - w.target_speed) * t2;
      speed_den += t2;
      const double dl = (f.l - l_ref) / w.lat_offset_scale;
      const double wk = (f.l - l_ref) * dl0 < 0.0 ? w.opposite_side_factor : 1.0;
      lat_num += wk * dl * dl;
      lat_den += wk * std::abs(dl);
    }
    if (consistency && previous_[k].valid) {
      cons_sum += std::hypot(c.x - previous_[k].x, c.y - previous_[k].y);
      ++cons_n;
    }
  }
  const double c_speed = speed_num / speed_den;
  const double c_progress = 1.0 / (1.0 + std::max(sT - f0.s, 0.0));
  const double c_lat = lat_num / lat_den;
  const double c_cons = cons_n > 0 ? cons_sum / cons_n : 0.0;
  cand.cost = w.speed * c_speed + w.progress * c_progress + w.lat_offset * c_lat +
              w.jerk_lat * lat.squared_jerk_integral(low_speed ? path_span : T) +
              w.jerk_lon * lon.squared_jerk_integral(T) +
              w.time * T + w.consistency * c_cons;
  return true;
}

bool LatticePlanner::collides(const TrajectoryPoint* pts, int n) const {
  return any_point_collides(pts, static_cast<std::size_t>(n), obstacles_, params_);
}

PlanResult LatticePlanner::plan(const PlanRequest& req, Trajectory& out) {
  if (!req.region) throw std::invalid_argument("LatticePlanner::plan: request has no region");
  const CartesianState& e = req.ego;
  if (!std::isfinite(e.x) || !std::isfinite(e.y) || !std::isfinite(e.heading) ||
      !std::isfinite(e.speed) || !std::isfinite(e.acceleration) || !std::isfinite(e.curvature))
    throw std::invalid_argument("LatticePlanner::plan: ego state has a non-finite field");
  if (req.max_validated < 1)
    throw std::invalid_argument(fmt::format("LatticePlanner::plan: max_validated must be >= 1, got {}", req.max_validated));
  out.points.clear();
  out.t0 = req.t_now;
  PlanResult result;

  FrenetState f0 = reference_->to_frenet(e);
  // A car that cannot reverse does not decelerate past its stop: from a standstill under a braking
  // command (the last cycle braked to 0 within its period) every polynomial went below ds/dt = 0 in
  // its first step and was rejected, so the cycle fell back (review16).
  f0.s_dd = std::max(f0.s_dd, -std::max(0.0, f0.s_d) / params_.dt);
  // Offsets in C_lat are from the centre of the ego's current lane (the authors' choice: it is what
  // makes a lane change cost something).
  const double l_ref = road_.lane_center_l(road_.lane_of_l(f0.l));
  const CycleStart start{f0, l_ref, f0.l - l_ref, std::hypot(f0.s_d, f0.l_d)};
  const PlanningContext ctx{f0, road_, params_.accel_max, params_.decel_max,
                            params_.speed_cap + params_.speed_cap_tolerance};
  req.region->sample(ctx, samples_);
  result.stats.candidates = static_cast<int>(samples_.size());
  if (samples_.empty()) {
    result.status = PlanStatus::kNoCandidate;
    return result;
  }

  obstacles_.clear();
  for (const Obstacle& o : req.obstacles) obstacles_.emplace_back(o);

  int max_n = 0;
  candidates_.resize(samples_.size());
  for (std::size_t i = 0; i < samples_.size(); ++i) {
    const EndState& s = samples_[i];
    if (!(s.t > 0.0) || !std::isfinite(s.t) || !std::isfinite(s.l) || !std::isfinite(s.v) ||
        (s.has_s && !std::isfinite(s.s)))
      throw std::invalid_argument("LatticePlanner::plan: region proposed a non-finite or T <= 0 end state");
    candidates_[i] = Candidate{s, 0.0, points_for(s.t, params_)};
    max_n = std::max(max_n, candidates_[i].n_points);
  }
  points_.resize(samples_.size() * static_cast<std::size_t>(max_n));

  previous_.clear();
  if (req.previous && params_.cost.consistency != 0.0) {
    previous_.resize(static_cast<std::size_t>(max_n));
    std::size_t hint = 0;
    for (int k = 0; k < max_n; ++k) {
      PreviousSample& q = previous_[k];
      q.valid = previous_at(*req.previous, req.t_now + k * params_.dt, hint, q.x, q.y);
    }
  }

  order_.clear();
  for (std::size_t i = 0; i < candidates_.size(); ++i) {
    if (build(start, candidates_[i], &points_[i * max_n])) {
      order_.push_back(static_cast<int>(i));
    } else {
      ++result.stats.infeasible;
    }
  }
  if (order_.empty()) {
    result.status = PlanStatus::kAllInfeasible;
    return result;
  }
  // Cheapest first; ties by index keep the result independent of the sort implementation.
  std::sort(order_.begin(), order_.end(), [&](int a, int b) {
    const double ca = candidates_[a].cost, cb = candidates_[b].cost;
    return ca < cb || (ca == cb && a < b);
  });
  for (int i : order_) {
    const Candidate& c = candidates_[i];
    const TrajectoryPoint* pts = &points_[static_cast<std::size_t>(i) * max_n];
    ++result.stats.collision_checked;
    if (collides(pts, c.n_points)) {
      ++result.stats.colliding;
      continue;
    }
    if (req.validator && !req.validator->valid(std::span<const TrajectoryPoint>(pts, static_cast<std::size_t>(c.n_points)))) {
      if (++result.stats.rejected >= req.max_validated) break;
      continue;
    }
    out.points.assign(pts, pts + c.n_points);
    out.end = c.end;
    out.cost = c.cost;
    result.status = PlanStatus::kOk;
    return result;
  }
  result.status = result.stats.rejected > 0 ? PlanStatus::kAllRejected : PlanStatus::kAllColliding;
  return result;
}

bool LatticePlanner::trajectory_collides(const Trajectory& trajectory, std::span<const Obstacle> obstacles) {
  obstacles_.clear();  // prepared once, not per point
  for (const Obstacle& o : obstacles) obstacles_.emplace_back(o);
  return any_point_collides(trajectory.points.data(), trajectory.points.size(), obstacles_, params_);
}

}  // namespace lgl::planning
