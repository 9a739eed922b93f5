// Highway simulator: a C++ re-implementation of HighwayEnv's highway-v0 (IDM/MOBIL traffic) plus an
// NDE-calibrated naturalistic traffic model, with per-episode safety and behaviour metrics.
#pragma once

#include <cstdint>
#include <limits>
#include <optional>
#include <memory>
#include <string>
#include <vector>

#include "lgl/sim/dynamics.hpp"
#include "lgl/sim/observation.hpp"

namespace lgl::sim {

/// Which model drives the other vehicles.
enum class TrafficModel { Idm, Nde };

/// HighwayEnv's DiscreteMetaAction labels, with the same integer values (for the DQN's action index).
enum class MetaAction : int { LaneLeft = 0, Idle = 1, LaneRight = 2, Faster = 3, Slower = 4 };

/// One ego command for one policy step. Continuous commands are held for all frames of the step
/// (HighwayEnv ContinuousAction); a meta action updates the MDPVehicle targets, and its lane/speed
/// controllers then run every frame.
struct EgoCommand {
  enum class Kind { Continuous, Meta };
  Kind kind = Kind::Continuous;
  double acceleration = 0.0;        ///< Continuous: longitudinal acceleration [m/s^2], clipped to ±SimConfig::max_acceleration
  double steering = 0.0;            ///< Continuous: front-wheel steering angle [rad], clipped to ±SimConfig::max_steering
  MetaAction meta = MetaAction::Idle;  ///< Meta: the discrete action

  static EgoCommand continuous(double acceleration, double steering) {
    EgoCommand c;
    c.kind = Kind::Continuous;
    c.acceleration = acceleration;
    c.steering = steering;
    return c;
  }
  static EgoCommand meta_action(MetaAction a) {
    EgoCommand c;
    c.kind = Kind::Meta;
    c.meta = a;
    return c;
  }
};

/// Parameters of the naturalistic (NDE-calibrated) traffic model; see docs/sim.md for sources.
struct NdeParams {
  double v0_mean = 34.6;          ///< mean of the per-driver desired speed [m/s] (calibrated)
  double v0_sd = 4.4;             ///< s.d. of the per-driver desired speed [m/s] (calibrated)
  double v0_min = 20.0;           ///< desired speed truncation, lower [m/s]
  double v0_max = 40.0;           ///< desired speed truncation, upper [m/s]
  double headway_median = 0.55;   ///< median of the per-driver desired time headway T (lognormal) [s] (calibrated)
  double headway_sigma_ln = 0.35; ///< log-s.d. of T [-] (calibrated)
  double headway_min = 0.3;       ///< lower clamp of T, max(headway_min, draw) [s]
  double jam_gap = 2.0;           ///< bumper-to-bumper jam distance s0 [m]
  double acc_max = 2.0;           ///< IDM maximum acceleration a [m/s^2] (NDE: 2)
  double comfort_brake = 4.0;     ///< IDM comfortable deceleration b [m/s^2] (NDE: 4)
  double acc_limit = 6.0;         ///< clip of the executed acceleration [m/s^2]
  double noise_sd = 0.3;          ///< stationary s.d. of the acceleration noise (NDE sigma) [m/s^2]
  double noise_tau = 1.0;         ///< correlation time of the Ornstein-Uhlenbeck acceleration noise [s]
  /// A driver decides when this < its timer (strict, float sum of dt): every 16 frames at 15 Hz [s] (NDE: 1 Hz)
  double lc_decision_period = 1.0;
  double lc_politeness = 0.1;     ///< MOBIL politeness p (NDE D2RL: 0.1)
  double lc_min_gain = 0.2;       ///< MOBIL incentive threshold [m/s^2]
  double lc_max_braking = 3.0;    ///< MOBIL safety: max braking imposed on the new follower [m/s^2] (NDE: 3)
  double lc_gain_scale = 1.0;     ///< gain giving the full probability (NADE SM-MOBIL: 1) [m/s^2]
  double lc_prob_max = 0.015;     ///< lane-change probability per decision at full gain [-] (calibrated)
  double lc_leader_range = 120.0; ///< no lane change without a same-lane leader within this centre distance [m] (NDE)
  double lc_min_speed = 22.0;     ///< NDE: no discretionary lane change below this speed [m/s]
  double spawn_cf_share = 0.6823141;  ///< NDE initialisation: share of car-following spawns [-]
  double spawn_ff_gap_min = 120.0;    ///< free-flow spawn bumper gap lower bound [m] (NDE: 120 + U{0..50})
  double spawn_ff_gap_span = 50.0;    ///< free-flow spawn gap uniform span [m]

  bool operator==(const NdeParams&) const = default;
};

/// Parameters of the per-episode metrics (docs/sim.md gives the exact definitions).
struct MetricsParams {
  double rss_rho = 0.1;         ///< RSS response time [s]
  double rss_accel = 5.0;       ///< RSS max acceleration during response a1 [m/s^2]
  double rss_brake_min = 5.0;   ///< RSS min braking of the rear car a2 [m/s^2]
  double rss_brake_max = 5.0;   ///< RSS max braking of the front car a3 [m/s^2]
  double sandwich_headway = 1.0;  ///< "close": bumper gap below this time headway of the following car [s]
  double sandwich_min_gap = 5.0;  ///< "close" also when the bumper gap is below this [m]
};

/// Simulator configuration (YAML-loadable, see lgl/sim/config.hpp; defaults = HighwayEnv highway-v0).
struct SimConfig {
  int lanes = 4;                       ///< number of lanes
  double lane_width = 4.0;             ///< lane width [m]
  double speed_limit = 30.0;           ///< lane speed limit [m/s]
  int vehicles_count = 50;             ///< other vehicles (besides the ego)
  double density = 1.0;                ///< vehicles_density: spawn gaps scale with 1/density [-]
  double duration = 40.0;              ///< episode length [s] (paper's experiment: 60)
  double simulation_frequency = 15.0;  ///< integration rate [Hz]
  /// Ego decision rate [Hz]. As in HighwayEnv, one decision lasts int(simulation_frequency //
  /// policy_frequency) frames (Python's float //), but the episode counts 1/policy_frequency per decision:
  /// at 4 Hz with 15 Hz frames a decision is held 3 frames (0.2 s) and a 40 s episode is 160 decisions,
  /// 480 frames (32 s simulated).
  double policy_frequency = 1.0;
  TrafficModel traffic = TrafficModel::Idm;  ///< model of the other vehicles
  std::uint64_t seed = 0;              ///< seed used by reset() without argument
  double ego_initial_speed = 25.0;     ///< ego speed at reset [m/s]
  int ego_initial_lane = -1;           ///< ego lane at reset; -1 = random
  double ego_spacing = 2.0;            ///< HighwayEnv ego_spacing [-]
  double max_acceleration = 10.0;      ///< clip of continuous acceleration commands [m/s^2] (authors: ±10)
  double max_steering = 0.7853981633974483;  ///< clip of continuous steering commands [rad] (±pi/4)
  /// Quantise continuous commands like HighwayEnv's float32 ContinuousAction: u = float32(cmd / max),
  /// then cmd = lmap(u, [-1, 1], [-max, max]) in double (used to replay the golden traces exactly).
  bool float32_action = false;
  std::vector<double> target_speeds{20.0, 25.0, 30.0};  ///< MDPVehicle target speeds, increasing [m/s]
  /// Length of every lane [m]. Past its end no car sees the others (HighwayEnv), so followers drove
  /// into the ego there. 0: HighwayEnv's 10 km, or longer where a car could reach the end within the
  /// duration (the farthest start + 1 km + 40 m/s, the top speed, times the duration); > 0: exactly that.
  double road_length = 0.0;
  IdmParams idm;                       ///< HighwayEnv IDM/MOBIL constants (traffic: idm)
  NdeParams nde;                       ///< naturalistic model parameters
  MetricsParams metrics;               ///< metric parameters
};

/// Range of SimConfig::density [-]: far outside it the spawn gaps (which scale with 1/density) put cars at
/// 1e301 m or on top of each other.
inline constexpr double kMinDensity = 0.01;
inline constexpr double kMaxDensity = 100.0;

/// Most frames one episode may have (duration x simulation_frequency).
inline constexpr double kMaxFrames = 1e8;
/// Most lanes and other vehicles a simulation may have.
inline constexpr int kMaxLanes = 16;
inline constexpr int kMaxVehicles = 1000;

/// Throws lgl::InputError "<where>.<key>: <why>" for the first field of `config` outside its range (e.g. a
/// negative lane width, an NDE v0_min above v0_max, more than kMaxFrames frames, a non-finite value).
void validate(const SimConfig& config, const std::string& where = "SimConfig");

/// Full state of one vehicle for starting from an exact given state (golden traces, `lgl sim --init`).
struct VehicleInit {
  int id = 0;                 ///< vehicle id
  bool is_ego = false;        ///< kind "ego" (exactly one) vs "idm"
  double x = 0.0;             ///< [m]
  double y = 0.0;             ///< [m]
  double heading = 0.0;       ///< [rad]
  double speed = 0.0;         ///< [m/s]
  int lane = 0;               ///< lane index (recomputed from y; used only for validation)
  int target_lane = -1;       ///< IDM/MDP target lane; -1 = current lane
  double target_speed = -1.0; ///< IDM/MDP target speed [m/s]; negative = initial speed
  double delta = 4.0;         ///< IDM exponent [-]
  double timer = -1.0;        ///< MOBIL timer [s]; negative = HighwayEnv's (x + y)·pi mod 1
  double length = 5.0;        ///< [m]
  double width = 2.0;         ///< [m]
};

/// An exact initial state: lane count and all vehicles in simulator order (the ego first or anywhere).
struct InitialState {
  int lanes = 4;
  std::vector<VehicleInit> vehicles;
  std::optional<double> simulation_frequency;  ///< the recording's rate [Hz], if the file gives one
  std::optional<EgoCommand> ego_action;        ///< the recording's held continuous ego command, if given
};

/// Throws lgl::InputError "<where>.<field>: <why>" if `state` cannot start a simulation: lanes outside
/// 1..kMaxLanes, too many vehicles, a non-finite number, a lane out of range, a duplicate id, not exactly
/// one ego.
void validate(const InitialState& state, const std::string& where = "initial state");

/// Per-frame ego measurements (docs/sim.md). TTC is +inf when there is no such car or it is not closing.
struct FrameMetrics {
  double speed = 0.0;           ///< ego speed [m/s]
  double gap_front = std::numeric_limits<double>::infinity();  ///< bumper gap to the same-lane leader [m]
  double gap_rear = std::numeric_limits<double>::infinity();   ///< bumper gap to the same-lane follower [m]
  double ttc_front = std::numeric_limits<double>::infinity();  ///< time to collision with the leader [s]
  double ttc_rear = std::numeric_limits<double>::infinity();   ///< time to collision with the follower [s]
  double rss_front = 0.0;       ///< RSS safe distance behind the leader [m] (0 without leader)
  bool rss_violation = false;   ///< gap_front < rss_front (R0 violated)
  bool sandwiched = false;      ///< close leader and close follower in the ego's lane
};

/// Per-episode ego metrics (exact definitions in docs/sim.md).
struct EpisodeMetrics {
  int frames = 0;               ///< simulated frames, up to the ego's crash frame
  double time = 0.0;            ///< simulated time frames / simulation_frequency [s]
  double mean_speed = 0.0;      ///< mean over frames of the ego speed after each frame [m/s]
  double distance = 0.0;        ///< ego x travelled [m]
  double min_ttc_front = std::numeric_limits<double>::infinity();  ///< [s]
  double min_ttc_rear = std::numeric_limits<double>::infinity();   ///< [s]
  bool crashed = false;         ///< ego crashed
  bool success = false;         ///< truncated (policy time reached the duration) without crashing
  int rss_violation_frames = 0; ///< frames with R0 violated
  int lane_changes = 0;         ///< changes of the ego's lane index between frames
  int lane_changes_left = 0;    ///< of these, to a smaller lane index (lane 0 is the leftmost)
  int lane_changes_right = 0;   ///< of these, to a larger lane index
  int overtakes_left = 0;       ///< vehicles passed while the ego was in a lane left of theirs
  int overtakes_right = 0;      ///< vehicles passed while the ego was in a lane right of theirs
  /// Of those, the pull-outs: vehicles the ego followed (at some frame its leader: the nearest vehicle ahead on
  /// the ego's lane) and then passed from the lane next to theirs, on the left / right of it, the vehicle still
  /// on the lane it was followed on: the pattern of Pf2 / Pf1 (data/preferences/pf2.pref, pf1.pref) with the
  /// leader, as the reasoning sees it (it selects the nearest car ahead per lane).
  int pull_out_overtakes_left = 0;
  int pull_out_overtakes_right = 0;  ///< see pull_out_overtakes_left
  std::vector<double> lane_time_share;  ///< fraction of frames in each lane (size = lanes)
  int sandwiched_frames = 0;    ///< frames sandwiched
  double sandwiched_time = 0.0; ///< sandwiched_frames / simulation_frequency [s]
};

/// RSS minimum safe longitudinal distance (pure). v_rear, v_front [m/s] -> [m].
double rss_safe_distance(double v_rear, double v_front, const MetricsParams& p = {});

/// The simulator. Deterministic: same config and seed give the same episode bit for bit.
class Simulator {
 public:
  explicit Simulator(SimConfig config = {});
  ~Simulator();
  Simulator(Simulator&&) noexcept;
  Simulator& operator=(Simulator&&) noexcept;
  Simulator(const Simulator&) = delete;
  Simulator& operator=(const Simulator&) = delete;

  /// New random episode from config().seed / the given seed.
  void reset();
  void reset(std::uint64_t seed);
  /// New episode from an exact state (IDM traffic); throws lgl::InputError on an invalid state.
  void reset(const InitialState& state);

  /// Snapshot for agents. The second form reuses `out`'s storage (no allocation once sized).
  [[nodiscard]] Observation observe() const;
  void observe(Observation& out) const;

  /// One policy step: frames_per_step() simulation frames with the command applied at the first, all of
  /// them even when the ego crashes in between (HighwayEnv _simulate). A no-op once done().
  void step(const EgoCommand& command);
  /// One simulation frame; `command` (if non-null) is applied first, else the previous one is held. A no-op
  /// once truncated(), or crashed() at a policy-step boundary: a crash inside a step lets that step finish,
  /// so frames_per_step() calls from a boundary give exactly one step().
  void step_frame(const EgoCommand* command);

  [[nodiscard]] bool done() const;       ///< crashed() || truncated()
  [[nodiscard]] bool crashed() const;    ///< the ego has crashed (from its crash frame on)
  /// HighwayEnv's truncation: policy_time() >= duration, at the end of a policy step only, i.e. after
  /// the least number of whole steps whose float sum of 1/policy_frequency reaches the duration.
  [[nodiscard]] bool truncated() const;
  /// Simulated time of the current state, frame() / simulation_frequency [s] (what agents plan with).
  [[nodiscard]] double time() const;
  /// HighwayEnv's env.time: 1/policy_frequency summed once per started policy step [s]. Equals time()
  /// at step boundaries (up to rounding) only when policy_frequency divides simulation_frequency.
  [[nodiscard]] double policy_time() const;
  [[nodiscard]] int frame() const;       ///< frames since reset
  [[nodiscard]] int frames_per_step() const;
  /// HighwayEnv's normalised highway-v0 reward of the current state, in [0, 1].
  [[nodiscard]] double reward() const;

  [[nodiscard]] const EpisodeMetrics& metrics() const;
  [[nodiscard]] const FrameMetrics& frame_metrics() const;  ///< measured after the last frame
  [[nodiscard]] const SimConfig& config() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace lgl::sim
