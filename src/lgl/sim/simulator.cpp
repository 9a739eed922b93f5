// Highway simulator: HighwayEnv highway-v0 semantics (act all, integrate all, collide all pairs, in
// road order) plus the NDE-calibrated traffic model. See docs/sim.md for fidelity notes.
#include "lgl/sim/simulator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <random>
#include <string>

#include <fmt/format.h>

#include "lgl/sim/dynamics.hpp"
#include "lgl/util/error.hpp"

namespace lgl::sim {

double rss_safe_distance(double v_rear, double v_front, const MetricsParams& p) {
  const double rho = p.rss_rho;
  const double v_resp = v_rear + rho * p.rss_accel;
  const double d = v_rear * rho + p.rss_accel * rho * rho / 2.0 + v_resp * v_resp / (2.0 * p.rss_brake_min) -
                   v_front * v_front / (2.0 * p.rss_brake_max);
  return std::max(0.0, d);
}

namespace {

constexpr double kVehicleLength = 5.0;  // HighwayEnv Vehicle.LENGTH (lane margins, heading update)
constexpr double kMaxSpeed = 40.0;
constexpr double kHighwayEnvRoadLength = 10000.0;  // highway-v0's StraightRoad [m]
constexpr double kMinSpeed = -40.0;
constexpr double kKpA = 1.0 / 0.6;
constexpr double kInf = std::numeric_limits<double>::infinity();

// Bumper-to-bumper gap [m] over closing speed [m/s]: 0 when the boxes touch, `otherwise` [s] while
// not closing in.
double time_to_collision(double gap, double closing, double otherwise) {
  if (gap <= 0.0) return 0.0;
  if (closing > 0.0) return gap / closing;
  return otherwise;
}

enum class Kind : unsigned char { Ego, Idm, Nde };

// Internal vehicle state (all the HighwayEnv attributes the dynamics read).
struct Veh {
  int id = 0;
  Kind kind = Kind::Idm;
  double x = 0, y = 0, heading = 0, speed = 0;       // [m], [m], [rad], [m/s]
  double length = 5.0, width = 2.0, diagonal = 0.0;  // [m]
  int lane = 0;
  int target_lane = 0;
  double target_speed = 0;  // [m/s]
  bool has_target_speed = true;  // plain Vehicle (continuous ego) has none: IDM reads 0
  double steering = 0, acceleration = 0;  // [rad], [m/s^2]
  bool crashed = false;
  bool has_impact = false;
  double impact_x = 0, impact_y = 0;  // pending impact displacement [m]
  double delta = 4.0;                 // IDM exponent [-]
  double timer = 0.0;                 // time since the last lane-change decision [s]
  // Ego (MDPVehicle) state.
  bool meta = false;
  int speed_index = 0;
  // NDE driver.
  double v0 = 30.0, headway = 1.5, noise = 0.0;  // desired speed [m/s], time headway [s], OU noise [m/s^2]
};

// Seeded generator with our own portable transforms (std distributions are implementation-defined).
struct Rng {
  std::mt19937_64 g;
  void seed(std::uint64_t s) { g.seed(s); }
  double uniform() { return static_cast<double>(g() >> 11) * 0x1.0p-53; }
  double uniform(double a, double b) { return a + (b - a) * uniform(); }
  int integer(int n) { return static_cast<int>(g() % static_cast<std::uint64_t>(n)); }
  double normal() {
    const double u1 = 1.0 - uniform();
    const double u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * kPi * u2);
  }
};

}  // namespace

struct Simulator::Impl {
  SimConfig cfg;
  Road road;
  double dt = 1.0 / 15.0;  // frame length [s]
  int frames_per_step = 1;
  double policy_period = 1.0;  // 1 / policy_frequency [s]
  // HighwayEnv's env.time: += 1/policy_frequency at the first frame of every policy step (float sum, as
  // Python's), truncated once it reaches the duration at the end of a step [s]
  double policy_time = 0.0;
  std::vector<Veh> v;
  int ego = 0;
  int frame = 0;
  Rng rng;
  // Metrics.
  EpisodeMetrics m;
  FrameMetrics fm;
  double speed_sum = 0.0;  // sum of the ego's speed over frames [m/s]
  double start_x = 0.0;    // the ego's x at reset [m]
  int prev_ego_lane = 0;
  std::vector<signed char> ahead;  // per vehicle: +1 ahead of the ego, -1 behind, 0 level
  std::vector<int> followed_lane;  // per vehicle: its lane when last the ego's leader (still ahead since), else -1
  int frame_leader = -1;           // the ego's same-lane leader in the last fill_frame_metrics(), -1: none
  std::vector<int> lane_frames;
  // NDE constants fixed per configuration (hoisted out of the per-vehicle, per-frame model).
  double nde_noise_phi = 0.0;    // OU decay per frame exp(-dt / noise_tau) [-]
  double nde_noise_scale = 0.0;  // OU innovation s.d. noise_sd * sqrt(1 - phi^2) [m/s^2]
  double nde_two_sqrt_ab = 0.0;  // 2 sqrt(a b) of the NDE IDM [m/s^2]

  explicit Impl(SimConfig c) : cfg(std::move(c)) { configure(); }

  void configure() {
    validate(cfg);
    road.lanes = cfg.lanes;
    road.lane_width = cfg.lane_width;
    road.speed_limit = cfg.speed_limit;
    dt = 1.0 / cfg.simulation_frequency;
    // int(simulation_frequency // policy_frequency) as HighwayEnv's _simulate (>= 1 as f_pol <= f_sim)
    frames_per_step = std::max(1, static_cast<int>(py_floordiv(cfg.simulation_frequency, cfg.policy_frequency)));
    policy_period = 1.0 / cfg.policy_frequency;
    nde_noise_phi = std::exp(-dt / cfg.nde.noise_tau);
    nde_noise_scale = cfg.nde.noise_sd * std::sqrt(1.0 - nde_noise_phi * nde_noise_phi);
    nde_two_sqrt_ab = 2.0 * std::sqrt(cfg.nde.acc_max * cfg.nde.comfort_brake);
  }

  // ---- road geometry (HighwayEnv StraightLane) ----
  [[nodiscard]] double lane_y(int lane) const { return lane * road.lane_width; }

  [[nodiscard]] int closest_lane(double x, double y, double heading) const {
    const double ang = heading == 0.0 ? 0.0 : std::abs(wrap_to_pi(heading - 0.0));
    const double ds = std::max(x - road.length, 0.0);
    const double dn = std::max(0.0 - x, 0.0);
    int best = 0;
    double best_d = kInf;
    for (int i = 0; i < road.lanes; ++i) {
      const double d = std::abs(y - lane_y(i)) + ds + dn + 1.0 * ang;
      if (d < best_d) {
        best_d = d;
        best = i;
      }
    }
    return best;
  }

  // Road.neighbour_vehicles(vehicles[i], lane): nearest on-lane (1 m margin) vehicle ahead / behind.
  void neighbours(int i, int lane, int& front, int& rear) const {
    const double s = v[i].x;
    const double ly = lane_y(lane);
    const double half = road.lane_width / 2.0 + 1.0;
    const double s_hi = road.length + kVehicleLength;
    front = rear = -1;
    double s_front = 0, s_rear = 0;
    const int n = static_cast<int>(v.size());
    for (int j = 0; j < n; ++j) {
      if (j == i) continue;
      const Veh& u = v[j];
      if (!(std::abs(u.y - ly) <= half && -kVehicleLength <= u.x && u.x < s_hi)) continue;
      const double su = u.x;
      if (s <= su && (front < 0 || su <= s_front)) {
        s_front = su;
        front = j;
      }
      if (su < s && (rear < 0 || su > s_rear)) {
        s_rear = su;
        rear = j;
      }
    }
  }

  [[nodiscard]] static double projected_dv(const Veh& e, const Veh& f) {
    double c, s, fc, fs;
    cos_sin(e.heading, c, s);
    cos_sin(f.heading, fc, fs);
    const double evx = e.speed * c, evy = e.speed * s;
    const double fvx = f.speed * fc, fvy = f.speed * fs;
    return (evx - fvx) * c + (evy - fvy) * s;
  }

  // IDMVehicle.acceleration evaluated by vehicle `self` for follower `e` and leader `f` (-1 = none).
  [[nodiscard]] double hw_acc(int self, int e, int f) const {
    if (e < 0) return 0.0;
    const Veh& E = v[e];
    double v0 = E.has_target_speed ? E.target_speed : 0.0;
    v0 = std::clamp(v0, 0.0, road.speed_limit);
    if (f < 0) return idm_acceleration(cfg.idm, v[self].delta, E.speed, v0, false, 0.0, 0.0);
    const Veh& F = v[f];
    return idm_acceleration(cfg.idm, v[self].delta, E.speed, v0, true, F.x - E.x, projected_dv(E, F));
  }

  [[nodiscard]] bool is_controlled(const Veh& u) const { return u.kind != Kind::Ego || u.meta; }

  [[nodiscard]] bool reachable(int lane, const Veh& u) const {
    return std::abs(u.y - lane_y(lane)) <= 2.0 * road.lane_width && 0.0 <= u.x && u.x < road.length + kVehicleLength;
  }

  // change_lane_policy part A: abort an ongoing change when a controlled car heads to the same lane close ahead.
  void abort_check(int i) {
    Veh& me = v[i];
    const int n = static_cast<int>(v.size());
    for (int j = 0; j < n; ++j) {
      if (j == i) continue;
      const Veh& u = v[j];
      if (u.lane != me.target_lane && is_controlled(u) && u.target_lane == me.target_lane) {
        const double d = u.x - me.x;
        const double d_star = idm_desired_gap(cfg.idm, me.speed, projected_dv(me, u));
        if (0.0 < d && d < d_star) {
          me.target_lane = me.lane;
          break;
        }
      }
    }
  }

  // MOBIL incentive of moving vehicle i from its lane (leader `of`, follower `orr`) to `lane` under the
  // car-following model acc(follower, leader), shared by IDM and NDE traffic. Empty when the new follower
  // would have to brake harder than max_braking, or (block_overlap) a target-lane car overlaps i.
  template <class Acc>
  [[nodiscard]] std::optional<double> mobil_gain(int i, int lane, int of, int orr, double politeness,
                                                 double max_braking, bool block_overlap, const Acc& acc) const {
    int nf, nr;
    neighbours(i, lane, nf, nr);
    const Veh& me = v[i];
    if (block_overlap) {
      if (nf >= 0 && v[nf].x - me.x < (v[nf].length + me.length) / 2.0) return std::nullopt;
      if (nr >= 0 && me.x - v[nr].x < (v[nr].length + me.length) / 2.0) return std::nullopt;
    }
    const double new_following_a = acc(nr, nf);
    const double new_following_pred_a = acc(nr, i);
    if (new_following_pred_a < -max_braking) return std::nullopt;
    const double self_pred_a = acc(i, nf);
    const double self_a = acc(i, of);
    const double old_following_a = acc(orr, i);
    const double old_following_pred_a = acc(orr, of);
    return self_pred_a - self_a +
           politeness * (new_following_pred_a - new_following_a + old_following_pred_a - old_following_a);
  }

  // Acceleration of vehicle i behind its leader `front`; during a lane change the smaller of that and the
  // one behind the target lane's leader (HighwayEnv IDMVehicle.act; NDE cars do the same).
  template <class Acc>
  [[nodiscard]] double follow_acc(int i, int front, const Acc& acc) const {
    double a = acc(i, front);
    const Veh& me = v[i];
    if (me.lane != me.target_lane) {
      int tf, tr;
      neighbours(i, me.target_lane, tf, tr);
      a = std::min(a, acc(i, tf));
    }
    return a;
  }

  void idm_act(int i) {
    const IdmParams& p = cfg.idm;
    Veh& me = v[i];
    if (me.crashed) return;
    int front, rear;  // current-lane neighbours: the lane decision below moves nobody
    neighbours(i, me.lane, front, rear);
    const auto acc = [this, i](int e, int f) { return hw_acc(i, e, f); };
    if (me.lane != me.target_lane) {
      abort_check(i);
    } else if (p.lane_change_delay < me.timer) {
      me.timer = 0.0;
      for (int cand : {me.lane - 1, me.lane + 1}) {
        if (cand < 0 || cand >= road.lanes) continue;
        if (!reachable(cand, me)) continue;
        if (std::abs(me.speed) < 1.0) continue;
        const std::optional<double> gain =
            mobil_gain(i, cand, front, rear, p.politeness, p.lane_change_max_braking_imposed, false, acc);
        if (gain && !(*gain < p.lane_change_min_acc_gain)) me.target_lane = cand;
      }
    }
    me.steering = steer_to(me, me.target_lane);
    me.acceleration = std::clamp(follow_acc(i, front, acc), -p.acc_max, p.acc_max);
  }

  // ---- NDE driver model ----
  // IDM with bumper gaps and per-driver v0 and T; the ego as follower uses v0 = its speed (>= 1), T = median.
  [[nodiscard]] double nde_acc(int e, int f) const {
    if (e < 0) return 0.0;
    const NdeParams& p = cfg.nde;
    const Veh& E = v[e];
    const double v0 = E.kind == Kind::Nde ? E.v0 : std::max(E.speed, 1.0);
    const double T = E.kind == Kind::Nde ? E.headway : p.headway_median;
    const double vv = std::max(E.speed, 0.0);
    double acc = p.acc_max * (1.0 - std::pow(vv / v0, 4.0));
    if (f >= 0) {
      const Veh& F = v[f];
      const double gap = std::max((F.x - E.x) - (F.length + E.length) / 2.0, 0.1);
      const double s_star =
          p.jam_gap + std::max(0.0, vv * T + vv * projected_dv(E, F) / nde_two_sqrt_ab);
      acc -= p.acc_max * (s_star / gap) * (s_star / gap);
    }
    return acc;
  }

  void nde_act(int i) {
    const NdeParams& p = cfg.nde;
    Veh& me = v[i];
    if (me.crashed) return;
    int front, rear;
    neighbours(i, me.lane, front, rear);
    const auto acc = [this](int e, int f) { return nde_acc(e, f); };
    if (me.lane != me.target_lane) {
      abort_check(i);
    } else if (p.lc_decision_period < me.timer) {
      me.timer = 0.0;
      const bool has_leader = front >= 0 && v[front].x - me.x <= p.lc_leader_range;
      if (has_leader && me.speed >= p.lc_min_speed) {
        double best_gain = -kInf;
        int best = -1;
        for (int cand : {me.lane - 1, me.lane + 1}) {
          if (cand < 0 || cand >= road.lanes) continue;
          const double g =
              mobil_gain(i, cand, front, rear, p.lc_politeness, p.lc_max_braking, true, acc).value_or(-kInf);
          if (g > best_gain) {
            best_gain = g;
            best = cand;
          }
        }
        if (best >= 0 && best_gain >= p.lc_min_gain) {
          const double prob = p.lc_prob_max * std::clamp(best_gain / p.lc_gain_scale, 0.0, 1.0);
          if (rng.uniform() < prob) me.target_lane = best;
        }
      }
    }
    me.steering = steer_to(me, me.target_lane);
    double a = follow_acc(i, front, acc);
    // Ornstein-Uhlenbeck acceleration noise with stationary s.d. noise_sd.
    me.noise = me.noise * nde_noise_phi + nde_noise_scale * rng.normal();
    a += me.noise;
    a = std::clamp(a, -p.acc_limit, p.acc_limit);
    a = std::max(a, -std::max(me.speed, 0.0) / dt);  // never reverse
    me.acceleration = a;
  }

  // ---- ego ----
  // lane_steering_control (already clipped to +-pi/3) with an exact fast path: centred (r = 0) and
  // heading 0 give steering 0.
  [[nodiscard]] double steer_to(const Veh& u, int lane) const {
    const double ly = lane_y(lane);
    if (u.y == ly && u.heading == 0.0) return 0.0;
    return lane_steering_control(u.y, u.heading, u.speed, ly);
  }

  [[nodiscard]] int speed_to_index(double speed) const {
    const auto& ts = cfg.target_speeds;
    const int n = static_cast<int>(ts.size());
    if (n == 1) return 0;
    const double x = (speed - ts.front()) / (ts.back() - ts.front());
    const double r = std::nearbyint(x * (n - 1));  // round half to even (default FP mode), as numpy
    return static_cast<int>(std::clamp(r, 0.0, static_cast<double>(n - 1)));
  }

  void ego_controller(Veh& e) {
    e.steering = steer_to(e, e.target_lane);
    e.acceleration = kKpA * (e.target_speed - e.speed);
  }

  // HighwayEnv ContinuousAction with a float32 action: lo + (u - (-1)) * (hi - lo) / (1 - (-1)).
  static double float32_lmap(double value, double range) {
    if (!(range > 0)) return 0.0;
    const auto u = static_cast<float>(value / range);
    return -range + (static_cast<double>(u) - -1.0) * (range - -range) / (1.0 - -1.0);
  }

  void apply_command(const EgoCommand& c) {
    Veh& e = v[ego];
    if (c.kind == EgoCommand::Kind::Continuous) {
      if (!std::isfinite(c.acceleration) || !std::isfinite(c.steering))
        throw InputError("ego command: acceleration/steering must be finite");
      e.meta = false;
      e.has_target_speed = false;
      e.acceleration = std::clamp(c.acceleration, -cfg.max_acceleration, cfg.max_acceleration);
      e.steering = std::clamp(c.steering, -cfg.max_steering, cfg.max_steering);
      if (cfg.float32_action) {
        e.acceleration = float32_lmap(e.acceleration, cfg.max_acceleration);
        e.steering = float32_lmap(e.steering, cfg.max_steering);
      }
      return;
    }
    if (!e.meta) {  // becoming an MDPVehicle: targets start from the current state
      e.meta = true;
      e.has_target_speed = true;
      e.target_lane = e.lane;
      e.speed_index = speed_to_index(e.speed);
      e.target_speed = cfg.target_speeds[e.speed_index];
    }
    const int n = static_cast<int>(cfg.target_speeds.size());
    switch (c.meta) {
      case MetaAction::Faster:
      case MetaAction::Slower: {
        const int idx = speed_to_index(e.speed) + (c.meta == MetaAction::Faster ? 1 : -1);
        e.speed_index = std::clamp(idx, 0, n - 1);
        e.target_speed = cfg.target_speeds[e.speed_index];
        break;
      }
      case MetaAction::LaneLeft:
      case MetaAction::LaneRight: {
        const int cand = std::clamp(e.target_lane + (c.meta == MetaAction::LaneRight ? 1 : -1), 0, road.lanes - 1);
        if (reachable(cand, e)) e.target_lane = cand;
        break;
      }
      case MetaAction::Idle:
        break;
      default:
        throw InputError("ego command: unknown meta action " + std::to_string(static_cast<int>(c.meta)));
    }
    // No controller call here: the act pass of this frame runs ego_controller for the meta ego anyway
    // (HighwayEnv computes it twice; the first result is overwritten unread).
  }

  // ---- one frame ----
  [[nodiscard]] bool at_step_boundary() const { return frame % frames_per_step == 0; }
  // HighwayEnv _is_truncated (time >= duration), checked after a whole policy step only
  [[nodiscard]] bool truncated() const { return at_step_boundary() && policy_time >= cfg.duration; }

  void frame_step(const EgoCommand* command) {
    if (at_step_boundary()) policy_time += policy_period;  // env.step: before simulating
    if (command) apply_command(*command);
    const int n = static_cast<int>(v.size());
    // road.act(): every vehicle in list order.
    for (int i = 0; i < n; ++i) {
      switch (v[i].kind) {
        case Kind::Ego:
          if (v[i].meta) ego_controller(v[i]);
          break;
        case Kind::Idm:
          idm_act(i);
          break;
        case Kind::Nde:
          nde_act(i);
          break;
      }
    }
    // road.step(dt): integrate all, then collide all pairs.
    for (int i = 0; i < n; ++i) integrate(v[i]);
    collide_all();
    ++frame;
    measure();
  }

  void integrate(Veh& u) const {
    if (u.kind != Kind::Ego) u.timer += dt;
    // clip_actions (writes back into the stored action)
    if (u.crashed) {
      u.steering = 0.0;
      u.acceleration = -1.0 * u.speed;
    }
    if (u.speed > kMaxSpeed) {
      u.acceleration = std::min(u.acceleration, 1.0 * (kMaxSpeed - u.speed));
    } else if (u.speed < kMinSpeed) {
      u.acceleration = std::max(u.acceleration, 1.0 * (kMinSpeed - u.speed));
    }
    Kinematics k{u.x, u.y, u.heading, u.speed};
    bicycle_step(k, u.acceleration, u.steering, dt, kVehicleLength);
    u.x = k.x;
    u.y = k.y;
    u.heading = k.heading;
    u.speed = k.speed;
    if (u.has_impact) {  // after the position update, as HighwayEnv
      u.x += u.impact_x;
      u.y += u.impact_y;
      u.crashed = true;
      u.has_impact = false;
    }
    u.lane = closest_lane(u.x, u.y, u.heading);
  }

  void collide_all() {
    const int n = static_cast<int>(v.size());
    for (int i = 0; i < n; ++i) {
      Veh& a = v[i];
      const double reach = a.speed * dt;
      // a's polygon and displacement, built for its first near neighbour only (most vehicles have none)
      std::optional<Polygon> pa;
      double adx = 0.0, ady = 0.0;
      for (int j = i + 1; j < n; ++j) {
        Veh& b = v[j];
        const double radius = (a.diagonal + b.diagonal) / 2.0 + reach;
        const double dx = b.x - a.x;
        if (std::abs(dx) > radius + 1e-9) continue;  // cheap reject, implied by the exact test below
        const double dy = b.y - a.y;
        if (std::sqrt(dx * dx + dy * dy) > radius) continue;
        if (!pa) {
          pa = vehicle_polygon(a.x, a.y, a.heading, a.length, a.width);
          double c, s;
          cos_sin(a.heading, c, s);
          adx = a.speed * c * dt;
          ady = a.speed * s * dt;
        }
        const Polygon pb = vehicle_polygon(b.x, b.y, b.heading, b.length, b.width);
        double bc, bs;
        cos_sin(b.heading, bc, bs);
        const CollisionTest t = polygons_intersecting(*pa, pb, adx, ady, b.speed * bc * dt, b.speed * bs * dt);
        if (t.will_intersect) {
          a.has_impact = b.has_impact = true;
          a.impact_x = t.tx / 2.0;
          a.impact_y = t.ty / 2.0;
          b.impact_x = -t.tx / 2.0;
          b.impact_y = -t.ty / 2.0;
        }
        if (t.intersecting) a.crashed = b.crashed = true;
      }
    }
  }

  // ---- metrics ----
  void reset_metrics() {
    m = EpisodeMetrics{};
    m.lane_time_share.assign(static_cast<std::size_t>(road.lanes), 0.0);
    lane_frames.assign(static_cast<std::size_t>(road.lanes), 0);
    fm = FrameMetrics{};
    speed_sum = 0.0;
    frame = 0;
    policy_time = 0.0;
    const Veh& e = v[ego];
    start_x = e.x;
    prev_ego_lane = e.lane;
    ahead.assign(v.size(), 0);
    followed_lane.assign(v.size(), -1);
    for (std::size_t j = 0; j < v.size(); ++j) ahead[j] = v[j].x > e.x ? 1 : (v[j].x < e.x ? -1 : 0);
    fill_frame_metrics();
    if (frame_leader >= 0 && ahead[static_cast<std::size_t>(frame_leader)] == 1)
      followed_lane[static_cast<std::size_t>(frame_leader)] = v[static_cast<std::size_t>(frame_leader)].lane;
  }

  void fill_frame_metrics() {
    const Veh& e = v[ego];
    const MetricsParams& p = cfg.metrics;
    fm = FrameMetrics{};
    fm.speed = e.speed;
    int front = -1, rear = -1;
    const int n = static_cast<int>(v.size());
    for (int j = 0; j < n; ++j) {  // same-lane (closest lane) leader/follower
      if (j == ego || v[j].lane != e.lane) continue;
      if (v[j].x >= e.x) {
        if (front < 0 || v[j].x < v[front].x) front = j;
      } else if (rear < 0 || v[j].x > v[rear].x) {
        rear = j;
      }
    }
    frame_leader = front;
    const double evx = e.speed * std::cos(e.heading);
    if (front >= 0) {
      const Veh& f = v[front];
      const double fvx = f.speed * std::cos(f.heading);
      fm.gap_front = (f.x - e.x) - (f.length + e.length) / 2.0;
      fm.ttc_front = time_to_collision(fm.gap_front, evx - fvx, fm.ttc_front);
      fm.rss_front = rss_safe_distance(evx, fvx, p);
      fm.rss_violation = fm.gap_front < fm.rss_front;
    }
    if (rear >= 0) {
      const Veh& r = v[rear];
      const double rvx = r.speed * std::cos(r.heading);
      fm.gap_rear = (e.x - r.x) - (r.length + e.length) / 2.0;
      fm.ttc_rear = time_to_collision(fm.gap_rear, rvx - evx, fm.ttc_rear);
      fm.sandwiched = front >= 0 && fm.gap_front < std::max(p.sandwich_min_gap, p.sandwich_headway * evx) &&
                      fm.gap_rear < std::max(p.sandwich_min_gap, p.sandwich_headway * rvx);
    }
  }

  void measure() {
    fill_frame_metrics();
    // The episode's metrics end with the ego's crash frame: the frames that finish the policy step
    // (HighwayEnv simulates them, the wreck braking) are not driving.
    if (m.crashed) return;
    const Veh& e = v[ego];
    m.frames = frame;
    m.time = frame * dt;
    speed_sum += e.speed;
    m.mean_speed = speed_sum / frame;
    m.distance = e.x - start_x;
    m.min_ttc_front = std::min(m.min_ttc_front, fm.ttc_front);
    m.min_ttc_rear = std::min(m.min_ttc_rear, fm.ttc_rear);
    m.crashed = e.crashed;
    if (fm.rss_violation) ++m.rss_violation_frames;
    if (fm.sandwiched) {
      ++m.sandwiched_frames;
      m.sandwiched_time = m.sandwiched_frames * dt;
    }
    if (e.lane != prev_ego_lane) {
      ++m.lane_changes;
      ++(e.lane < prev_ego_lane ? m.lane_changes_left : m.lane_changes_right);
    }
    prev_ego_lane = e.lane;
    ++lane_frames[static_cast<std::size_t>(e.lane)];
    for (int l = 0; l < road.lanes; ++l)
      m.lane_time_share[static_cast<std::size_t>(l)] = static_cast<double>(lane_frames[static_cast<std::size_t>(l)]) / frame;
    const int n = static_cast<int>(v.size());
    for (int j = 0; j < n; ++j) {
      if (j == ego) continue;
      const Veh& u = v[j];
      const signed char now = u.x > e.x ? 1 : (u.x < e.x ? -1 : 0);
      if (now == 0) continue;  // level: keep the previous side
      const auto k = static_cast<std::size_t>(j);
      if (ahead[k] == 1 && now == -1) {
        if (e.lane < u.lane) ++m.overtakes_left;
        if (e.lane > u.lane) ++m.overtakes_right;
        if (followed_lane[k] == u.lane && e.lane == u.lane - 1) ++m.pull_out_overtakes_left;
        if (followed_lane[k] == u.lane && e.lane == u.lane + 1) ++m.pull_out_overtakes_right;
      }
      if (now == -1) followed_lane[k] = -1;
      else if (j == frame_leader) followed_lane[k] = u.lane;  // the ego follows it now
      ahead[k] = now;
    }
    m.success = !e.crashed && truncated();
  }

  // ---- spawning ----
  Veh make_vehicle(int id, Kind kind, double x, double y, double speed) const {
    Veh u;
    u.id = id;
    u.kind = kind;
    u.x = x;
    u.y = y;
    u.speed = speed;
    u.diagonal = std::sqrt(u.length * u.length + u.width * u.width);
    u.lane = closest_lane(x, y, 0.0);
    u.target_lane = u.lane;
    u.target_speed = speed;
    return u;
  }

  void init_ego(Veh& e) {
    e.meta = false;
    e.has_target_speed = false;
    e.speed_index = speed_to_index(e.speed);
    e.target_lane = e.lane;
    e.target_speed = cfg.target_speeds[static_cast<std::size_t>(e.speed_index)];
  }

  void spawn_idm() {
    const double factor = std::exp(-5.0 / 40.0 * road.lanes);
    // Ego: Vehicle.create_random(speed = ego_initial_speed, lane = initial, spacing = ego_spacing).
    const int ego_lane = cfg.ego_initial_lane >= 0 ? cfg.ego_initial_lane : rng.integer(road.lanes);
    const double ego_speed = cfg.ego_initial_speed;
    double offset = cfg.ego_spacing * (12.0 + 1.0 * ego_speed) * factor;
    double x0 = 3.0 * offset;
    x0 += offset * rng.uniform(0.9, 1.1);
    v.push_back(make_vehicle(0, Kind::Ego, x0, lane_y(ego_lane), ego_speed));
    double max_x = x0;
    for (int k = 1; k <= cfg.vehicles_count; ++k) {
      const int lane = rng.integer(road.lanes);
      const double speed = rng.uniform(0.7 * road.speed_limit, 0.8 * road.speed_limit);
      offset = (1.0 / cfg.density) * (12.0 + 1.0 * speed) * factor;
      const double x = max_x + offset * rng.uniform(0.9, 1.1);
      Veh u = make_vehicle(k, Kind::Idm, x, lane_y(lane), speed);
      u.delta = rng.uniform(3.5, 4.5);
      u.timer = py_mod((u.x + u.y) * kPi, cfg.idm.lane_change_delay);
      v.push_back(u);
      max_x = std::max(max_x, x);
    }
  }

  double sample_v0() {
    const NdeParams& p = cfg.nde;
    for (int k = 0; k < 100; ++k) {
      const double s = p.v0_mean + p.v0_sd * rng.normal();
      if (s >= p.v0_min && s <= p.v0_max) return s;
    }
    return p.v0_mean;
  }

  // NDE-style initialisation: per lane, forward from a start point, car-following gaps with the
  // driver's headway (share spawn_cf_share) or free-flow gaps; nothing behind the ego in its lane.
  void spawn_nde() {
    const NdeParams& p = cfg.nde;
    const int ego_lane = cfg.ego_initial_lane >= 0 ? cfg.ego_initial_lane : rng.integer(road.lanes);
    const double ego_x = 200.0;
    v.push_back(make_vehicle(0, Kind::Ego, ego_x, lane_y(ego_lane), cfg.ego_initial_speed));
    std::vector<double> last_x(static_cast<std::size_t>(road.lanes));
    std::vector<double> last_v(static_cast<std::size_t>(road.lanes));
    std::vector<double> last_len(static_cast<std::size_t>(road.lanes), 5.0);
    std::vector<bool> started(static_cast<std::size_t>(road.lanes), false);
    last_x[static_cast<std::size_t>(ego_lane)] = ego_x;
    last_v[static_cast<std::size_t>(ego_lane)] = cfg.ego_initial_speed;
    started[static_cast<std::size_t>(ego_lane)] = true;
    for (int k = 1; k <= cfg.vehicles_count; ++k) {
      // Fill the lane whose last vehicle is furthest behind, so that lanes grow evenly.
      int lane = 0;
      double best = kInf;
      for (int l = 0; l < road.lanes; ++l) {
        const double lx = started[static_cast<std::size_t>(l)] ? last_x[static_cast<std::size_t>(l)] : ego_x - 100.0;
        if (lx < best) {
          best = lx;
          lane = l;
        }
      }
      const auto L = static_cast<std::size_t>(lane);
      const double v0 = sample_v0();
      const double T = std::max(p.headway_min, p.headway_median * std::exp(p.headway_sigma_ln * rng.normal()));
      double x, speed;
      if (!started[L]) {
        x = ego_x - 100.0 + rng.uniform(0.0, 50.0);
        speed = std::clamp(v0 - std::abs(rng.normal()), 20.0, 40.0);
        started[L] = true;
      } else if (rng.uniform() < p.spawn_cf_share) {
        speed = std::clamp(last_v[L] + std::clamp(0.2 + rng.normal(), -2.0, 2.0), 20.0, 40.0);
        speed = std::min(speed, v0);
        const double gap = (p.jam_gap + last_v[L] * T) / cfg.density;
        x = last_x[L] + gap + (last_len[L] + 5.0) / 2.0;
      } else {
        speed = std::clamp(v0 - std::abs(rng.normal()), 20.0, 40.0);
        const double gap = (p.spawn_ff_gap_min + rng.uniform(0.0, p.spawn_ff_gap_span)) / cfg.density;
        x = last_x[L] + gap + (last_len[L] + 5.0) / 2.0;
      }
      Veh u = make_vehicle(k, Kind::Nde, x, lane_y(lane), speed);
      u.v0 = v0;
      u.headway = T;
      u.timer = rng.uniform(0.0, p.lc_decision_period);
      u.noise = p.noise_sd * rng.normal();
      v.push_back(u);
      last_x[L] = x;
      last_v[L] = speed;
      last_len[L] = u.length;
    }
  }

  void reset_random(std::uint64_t seed) {
    rng.seed(seed);
    v.clear();
    v.reserve(static_cast<std::size_t>(cfg.vehicles_count) + 1);
    if (cfg.traffic == TrafficModel::Idm) {
      spawn_idm();
    } else {
      spawn_nde();
    }
    ego = 0;
    init_ego(v[0]);
    double farthest = 0.0;
    for (const Veh& u : v) farthest = std::max(farthest, u.x);
    size_road(farthest);
    reset_metrics();
  }

  // Before any car moves: the road's end only matters to cars that reach it.
  void size_road(double farthest_start_x) {
    road.length = cfg.road_length > 0.0
                      ? cfg.road_length
                      : std::max(kHighwayEnvRoadLength, farthest_start_x + 1000.0 + kMaxSpeed * cfg.duration);
  }

  void reset_state(const InitialState& s) {
    validate(s);
    cfg.lanes = s.lanes;
    configure();
    rng.seed(cfg.seed);
    v.clear();
    double farthest = 0.0;
    for (const VehicleInit& w : s.vehicles) farthest = std::max(farthest, w.x);
    size_road(farthest);  // before closest_lane, which measures from the road's end
    for (std::size_t k = 0; k < s.vehicles.size(); ++k) {
      const VehicleInit& w = s.vehicles[k];
      Veh u = make_vehicle(w.id, w.is_ego ? Kind::Ego : Kind::Idm, w.x, w.y, w.speed);
      u.heading = w.heading;
      u.length = w.length;
      u.width = w.width;
      u.diagonal = std::sqrt(u.length * u.length + u.width * u.width);
      u.lane = closest_lane(u.x, u.y, u.heading);
      u.target_lane = w.target_lane >= 0 ? w.target_lane : u.lane;
      u.target_speed = w.target_speed >= 0 ? w.target_speed : w.speed;
      u.delta = w.delta;
      u.timer = w.timer >= 0 ? w.timer : py_mod((u.x + u.y) * kPi, cfg.idm.lane_change_delay);
      if (w.is_ego) {
        ego = static_cast<int>(v.size());
        init_ego(u);
      }
      v.push_back(u);
    }
    reset_metrics();
  }

  void fill_state(VehicleState& o, const Veh& u) const {
    o.id = u.id;
    o.x = u.x;
    o.y = u.y;
    o.heading = u.heading;
    o.speed = u.speed;
    o.lane = u.lane;
    o.length = u.length;
    o.width = u.width;
    o.crashed = u.crashed;
  }

  void observe(Observation& o) const {
    o.time = frame * dt;
    o.frame = frame;
    o.road = road;
    const Veh& e = v[ego];
    fill_state(o.ego, e);
    o.ego_target_lane = e.meta ? e.target_lane : e.lane;
    o.ego_target_speed = e.meta ? e.target_speed : e.speed;
    o.ego_acceleration = e.acceleration;
    o.ego_steering = e.steering;
    o.command_period = frames_per_step * dt;
    o.others.resize(v.size() - 1);
    std::size_t k = 0;
    for (std::size_t j = 0; j < v.size(); ++j) {
      if (static_cast<int>(j) == ego) continue;
      fill_state(o.others[k++], v[j]);
    }
  }
};

void validate(const InitialState& s, const std::string& where) {
  if (s.lanes < 1 || s.lanes > kMaxLanes)
    throw InputError(key_path(where, "lanes") + fmt::format(": must be in 1..{}, got {}", kMaxLanes, s.lanes));
  if (s.simulation_frequency && !(*s.simulation_frequency >= 1.0 && *s.simulation_frequency <= 1000.0))
    throw InputError(key_path(where, "simulation_frequency") +
                     fmt::format(": must be in [1, 1000] [Hz], got {}", *s.simulation_frequency));
  if (s.ego_action && !(std::isfinite(s.ego_action->acceleration) && std::isfinite(s.ego_action->steering)))
    throw InputError(key_path(where, "ego_action") + ": non-finite number");
  if (s.vehicles.size() > static_cast<std::size_t>(kMaxVehicles) + 1)
    throw InputError(key_path(where, "vehicles") + fmt::format(": at most {} vehicles besides the ego, got {}", kMaxVehicles,
                                                                 s.vehicles.size() - 1));
  int egos = 0;
  for (std::size_t k = 0; k < s.vehicles.size(); ++k) {
    const VehicleInit& w = s.vehicles[k];
    const std::string at = key_path(where, fmt::format("vehicles[{}]", k));
    for (double q : {w.x, w.y, w.heading, w.speed, w.length, w.width, w.delta, w.timer, w.target_speed})
      if (!std::isfinite(q)) throw InputError(at + ": non-finite number");
    if (std::abs(w.speed) > 100.0) throw InputError(fmt::format("{}.speed: must be within ±100 [m/s], got {}", at, w.speed));
    if (w.target_speed > 100.0) throw InputError(fmt::format("{}.target_speed: must be at most 100 [m/s], got {}", at, w.target_speed));
    if (!(w.length > 0) || !(w.width > 0) || w.length > 100.0 || w.width > 100.0)
      throw InputError(at + ": length/width must be in (0, 100] [m]");
    // plausible ranges: a position of 1e300 m lost the car's length to rounding (distance 0); the lane width
    // is the config's, not known here, so y is only kept far from such values
    if (std::abs(w.x) > 1e6) throw InputError(fmt::format("{}.x: must be within ±1e6 [m], got {}", at, w.x));
    if (std::abs(w.y) > 1e4) throw InputError(fmt::format("{}.y: must be within ±1e4 [m], got {}", at, w.y));
    if (!(w.delta > 0.0) || w.delta > 100.0) throw InputError(fmt::format("{}.delta: must be in (0, 100], got {}", at, w.delta));
    if (w.lane < -1 || w.lane >= s.lanes) throw InputError(fmt::format("{}.lane: out of range, got {}", at, w.lane));
    if (w.target_lane < -1 || w.target_lane >= s.lanes)
      throw InputError(fmt::format("{}.target_lane: out of range, got {}", at, w.target_lane));
    for (std::size_t j = 0; j < k; ++j)
      if (s.vehicles[j].id == w.id) throw InputError(fmt::format("{}.id: duplicate id {}", at, w.id));
    egos += w.is_ego ? 1 : 0;
  }
  if (egos != 1)
    throw InputError(key_path(where, "vehicles") + fmt::format(": need exactly one vehicle of kind \"ego\", got {}", egos));
}

void validate(const SimConfig& c, const std::string& where) {
  auto bad = [&where](const std::string& key, const std::string& why) {
    throw InputError(key_path(where, key) + ": " + why);
  };
  // value in [lo, hi] (and finite); `why` says so in the message
  auto in = [&bad](double v, double lo, double hi, const std::string& key, const char* why) {
    if (!std::isfinite(v) || v < lo || v > hi) bad(key, fmt::format("{}, got {}", why, v));
  };
  auto above = [&bad](double v, double lo, const std::string& key, const char* why) {
    if (!std::isfinite(v) || !(v > lo)) bad(key, fmt::format("{}, got {}", why, v));
  };
  constexpr double kInf = std::numeric_limits<double>::infinity();
  if (c.lanes < 1 || c.lanes > kMaxLanes) bad("lanes", fmt::format("must be in 1..{}, got {}", kMaxLanes, c.lanes));
  above(c.lane_width, 0.0, "lane_width", "must be > 0 [m]");
  above(c.speed_limit, 0.0, "speed_limit", "must be > 0 [m/s]");
  if (c.vehicles_count < 0 || c.vehicles_count > kMaxVehicles)
    bad("vehicles_count", fmt::format("must be in 0..{}, got {}", kMaxVehicles, c.vehicles_count));
  if (!(c.density >= kMinDensity && c.density <= kMaxDensity))
    bad("density", fmt::format("must be in [{}, {}], got {}", kMinDensity, kMaxDensity, c.density));
  in(c.simulation_frequency, 1.0, 1000.0, "simulation_frequency", "must be in [1, 1000] [Hz]");
  if (!std::isfinite(c.policy_frequency) || c.policy_frequency < 1e-3 || c.policy_frequency > c.simulation_frequency)
    bad("policy_frequency", fmt::format("must be in [0.001, simulation_frequency] [Hz], got {}", c.policy_frequency));
  above(c.duration, 0.0, "duration", "must be > 0 [s]");
  if (c.duration * c.simulation_frequency > kMaxFrames)
    bad("duration", fmt::format("{} s at {} Hz is more than {} frames", c.duration, c.simulation_frequency, kMaxFrames));
  if (c.duration * c.simulation_frequency < 1.0)
    bad("duration", fmt::format("{} s at {} Hz is less than one frame", c.duration, c.simulation_frequency));
  in(c.ego_initial_speed, 0.0, 100.0, "ego_initial_speed", "must be in [0, 100] [m/s]");
  if (c.ego_initial_lane < -1 || c.ego_initial_lane >= c.lanes)
    bad("ego_initial_lane", fmt::format("must be in 0..lanes-1 (or -1: random), got {}", c.ego_initial_lane));
  above(c.ego_spacing, 0.0, "ego_spacing", "must be > 0");
  above(c.max_acceleration, 0.0, "max_acceleration", "must be > 0 [m/s^2]");
  if (!std::isfinite(c.max_steering) || !(c.max_steering > 0) || c.max_steering > kPi / 2)
    bad("max_steering", fmt::format("must be in (0, pi/2] [rad], got {}", c.max_steering));
  if (!std::isfinite(c.road_length) || c.road_length < 0.0 || c.road_length > 1e9)
    bad("road_length", fmt::format("must be in [0, 1e9] [m] (0: long enough for the duration), got {}", c.road_length));
  if (c.target_speeds.empty()) bad("target_speeds", "must not be empty");
  for (std::size_t i = 0; i < c.target_speeds.size(); ++i) {
    in(c.target_speeds[i], 0.0, 100.0, fmt::format("target_speeds[{}]", i), "must be in [0, 100] [m/s]");
    // speed_to_index maps a speed linearly onto the list's span (HighwayEnv's linspace): equal ends
    // divided by zero
    if (i > 0 && !(c.target_speeds[i] > c.target_speeds[i - 1]))
      bad(fmt::format("target_speeds[{}]", i),
          fmt::format("must be above target_speeds[{}] (the list increases), got {} after {}", i - 1,
                      c.target_speeds[i], c.target_speeds[i - 1]));
  }
  const NdeParams& n = c.nde;
  in(n.v0_mean, 0.0, 100.0, "nde.v0_mean", "must be in [0, 100] [m/s]");
  in(n.v0_sd, 0.0, kInf, "nde.v0_sd", "must be >= 0 [m/s]");
  // IDM divides by the desired speed
  in(n.v0_min, 1.0, 100.0, "nde.v0_min", "must be in [1, 100] [m/s]");
  in(n.v0_max, n.v0_min, 100.0, "nde.v0_max", "must be in [v0_min, 100] [m/s]");
  // a driver whose draws all miss [v0_min, v0_max] gets the mean (sample_v0)
  in(n.v0_mean, n.v0_min, n.v0_max, "nde.v0_mean", "must be in [v0_min, v0_max] [m/s]");
  above(n.headway_median, 0.0, "nde.headway_median", "must be > 0 [s]");
  in(n.headway_sigma_ln, 0.0, kInf, "nde.headway_sigma_ln", "must be >= 0");
  in(n.headway_min, 0.0, kInf, "nde.headway_min", "must be >= 0 [s]");
  in(n.jam_gap, 0.0, kInf, "nde.jam_gap", "must be >= 0 [m]");
  above(n.acc_max, 0.0, "nde.acc_max", "must be > 0 [m/s^2]");
  above(n.comfort_brake, 0.0, "nde.comfort_brake", "must be > 0 [m/s^2]");
  above(n.acc_limit, 0.0, "nde.acc_limit", "must be > 0 [m/s^2]");
  in(n.noise_sd, 0.0, kInf, "nde.noise_sd", "must be >= 0 [m/s^2]");
  above(n.noise_tau, 0.0, "nde.noise_tau", "must be > 0 [s]");
  above(n.lc_decision_period, 0.0, "nde.lc_decision_period", "must be > 0 [s]");
  in(n.lc_politeness, 0.0, kInf, "nde.lc_politeness", "must be >= 0");
  in(n.lc_min_gain, -kInf, kInf, "nde.lc_min_gain", "must be finite [m/s^2]");
  in(n.lc_max_braking, 0.0, kInf, "nde.lc_max_braking", "must be >= 0 [m/s^2]");
  above(n.lc_gain_scale, 0.0, "nde.lc_gain_scale", "must be > 0 [m/s^2]");
  in(n.lc_prob_max, 0.0, 1.0, "nde.lc_prob_max", "must be in [0, 1]");
  in(n.lc_leader_range, 0.0, kInf, "nde.lc_leader_range", "must be >= 0 [m]");
  in(n.lc_min_speed, 0.0, kInf, "nde.lc_min_speed", "must be >= 0 [m/s]");
  in(n.spawn_cf_share, 0.0, 1.0, "nde.spawn_cf_share", "must be in [0, 1]");
  in(n.spawn_ff_gap_min, 0.0, kInf, "nde.spawn_ff_gap_min", "must be >= 0 [m]");
  in(n.spawn_ff_gap_span, 0.0, kInf, "nde.spawn_ff_gap_span", "must be >= 0 [m]");
  const IdmParams& d = c.idm;
  above(d.comfort_acc_max, 0.0, "idm.comfort_acc_max", "must be > 0 [m/s^2]");
  in(d.comfort_acc_min, -kInf, -1e-9, "idm.comfort_acc_min", "must be < 0 [m/s^2] (a deceleration)");
  in(d.distance_wanted, 0.0, kInf, "idm.distance_wanted", "must be >= 0 [m]");
  in(d.time_wanted, 0.0, kInf, "idm.time_wanted", "must be >= 0 [s]");
  above(d.acc_max, 0.0, "idm.acc_max", "must be > 0 [m/s^2]");
  in(d.politeness, 0.0, kInf, "idm.politeness", "must be >= 0");
  in(d.lane_change_min_acc_gain, -kInf, kInf, "idm.lane_change_min_acc_gain", "must be finite [m/s^2]");
  in(d.lane_change_max_braking_imposed, 0.0, kInf, "idm.lane_change_max_braking_imposed", "must be >= 0 [m/s^2]");
  above(d.lane_change_delay, 0.0, "idm.lane_change_delay", "must be > 0 [s]");
  const MetricsParams& m = c.metrics;
  in(m.rss_rho, 0.0, kInf, "metrics.rss_rho", "must be >= 0 [s]");
  in(m.rss_accel, 0.0, kInf, "metrics.rss_accel", "must be >= 0 [m/s^2]");
  above(m.rss_brake_min, 0.0, "metrics.rss_brake_min", "must be > 0 [m/s^2]");
  above(m.rss_brake_max, 0.0, "metrics.rss_brake_max", "must be > 0 [m/s^2]");
  in(m.sandwich_headway, 0.0, kInf, "metrics.sandwich_headway", "must be >= 0 [s]");
  in(m.sandwich_min_gap, 0.0, kInf, "metrics.sandwich_min_gap", "must be >= 0 [m]");
}

Simulator::Simulator(SimConfig config) : impl_(std::make_unique<Impl>(std::move(config))) { reset(); }
Simulator::~Simulator() = default;
Simulator::Simulator(Simulator&&) noexcept = default;
Simulator& Simulator::operator=(Simulator&&) noexcept = default;

void Simulator::reset() { impl_->reset_random(impl_->cfg.seed); }
void Simulator::reset(std::uint64_t seed) { impl_->reset_random(seed); }
void Simulator::reset(const InitialState& state) { impl_->reset_state(state); }

Observation Simulator::observe() const {
  Observation o;
  impl_->observe(o);
  return o;
}
void Simulator::observe(Observation& out) const { impl_->observe(out); }

void Simulator::step(const EgoCommand& command) {
  if (done()) return;
  // Every frame, also after a crash (HighwayEnv's _simulate has no termination check inside); the
  // truncation check only matters when step_frame() left the episode in the middle of a step.
  impl_->frame_step(&command);
  for (int k = 1; k < impl_->frames_per_step && !impl_->truncated(); ++k) impl_->frame_step(nullptr);
}

void Simulator::step_frame(const EgoCommand* command) {
  // A crash inside a policy step still lets the step finish, so frames_per_step() calls equal one step().
  if (impl_->truncated() || (crashed() && impl_->at_step_boundary())) return;
  impl_->frame_step(command);
}

bool Simulator::done() const { return crashed() || truncated(); }
bool Simulator::crashed() const { return impl_->v[impl_->ego].crashed; }
bool Simulator::truncated() const { return impl_->truncated(); }
double Simulator::time() const { return impl_->frame * impl_->dt; }
double Simulator::policy_time() const { return impl_->policy_time; }
int Simulator::frame() const { return impl_->frame; }
int Simulator::frames_per_step() const { return impl_->frames_per_step; }

double Simulator::reward() const {
  const auto& I = *impl_;
  const Veh& e = I.v[I.ego];
  const int lane = e.meta ? e.target_lane : e.lane;
  const double right = static_cast<double>(lane) / std::max(I.road.lanes - 1, 1);
  const double forward = e.speed * std::cos(e.heading);
  const double high_speed = std::clamp((forward - 20.0) / (30.0 - 20.0), 0.0, 1.0);
  const double raw = -1.0 * (e.crashed ? 1.0 : 0.0) + 0.1 * right + 0.4 * high_speed;
  const double r = (raw - -1.0) / (0.4 + 0.1 - -1.0);
  const bool on_road = std::abs(e.y - I.lane_y(e.lane)) <= I.road.lane_width / 2.0 && -kVehicleLength <= e.x &&
                       e.x < I.road.length + kVehicleLength;
  return on_road ? r : 0.0;
}

const EpisodeMetrics& Simulator::metrics() const { return impl_->m; }
const FrameMetrics& Simulator::frame_metrics() const { return impl_->fm; }
const SimConfig& Simulator::config() const { return impl_->cfg; }

}  // namespace lgl::sim
