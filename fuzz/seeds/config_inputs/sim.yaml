# Highway simulator configuration (lgl::sim::SimConfig). Defaults = HighwayEnv highway-v0.
# Every key is optional; an unknown key or a wrong type is an error naming the key.
lanes: 4                      # number of lanes [-]; lane 0 is the leftmost
lane_width: 4.0               # lane width [m]
speed_limit: 30.0             # speed limit of every lane [m/s] (clips IDM target speeds)
vehicles_count: 50            # other vehicles besides the ego [-]
density: 1.0                  # vehicles_density: spawn gaps scale with 1/density [-], in [0.01, 100]
duration: 40.0                # episode length [s] (HighwayEnv default 40; the paper's experiment 60)
road_length: 0                # lane length [m]; 0 = HighwayEnv's 10 km, longer if a car could reach the end within the duration
simulation_frequency: 15.0    # integration rate [Hz] (dt = 1/15 s)
policy_frequency: 1.0         # ego decision rate [Hz] (HighwayEnv default 1; the authors' LGL loop 15); a decision
                              # lasts simulation_frequency // policy_frequency frames (Python's float floor
                              # division), as in HighwayEnv
traffic: idm                  # other vehicles: idm (HighwayEnv IDM + MOBIL) | nde (naturalistic)
seed: 0                       # seed of reset() without argument [-]
ego_initial_speed: 25.0       # ego speed at reset [m/s]
ego_initial_lane: -1          # ego lane at reset [-]; -1 = random
ego_spacing: 2.0              # HighwayEnv ego_spacing [-] (ego x0 = 4 * 2 * (12 + v) exp(-lanes/8) on average)
max_acceleration: 10.0        # clip of continuous acceleration commands [m/s^2] (authors: +-10)
max_steering: 0.7853981633974483  # clip of continuous steering commands [rad] (+-pi/4)
float32_action: false         # quantise continuous commands like HighwayEnv's float32 action [-]
target_speeds: [20.0, 25.0, 30.0]  # MDPVehicle target speeds for FASTER/SLOWER, increasing [m/s]
idm:                          # HighwayEnv IDMVehicle constants (used when traffic: idm)
  comfort_acc_max: 3.0        # IDM a [m/s^2]
  comfort_acc_min: -5.0       # IDM b (negative) [m/s^2]
  distance_wanted: 10.0       # IDM s0, centre-to-centre (5 m + one car length) [m]
  time_wanted: 1.5            # IDM T [s]
  acc_max: 6.0                # clip of the executed acceleration [m/s^2]
  politeness: 0.0             # MOBIL p [-]
  lane_change_min_acc_gain: 0.2         # MOBIL incentive threshold [m/s^2]
  lane_change_max_braking_imposed: 2.0  # MOBIL safety limit [m/s^2]
  lane_change_delay: 1.0      # MOBIL decision period [s]
nde:                          # naturalistic traffic model (used when traffic: nde); see docs/sim.md
  v0_mean: 34.6               # mean per-driver desired speed [m/s]
  v0_sd: 4.4                  # s.d. of the desired speed [m/s]
  v0_min: 20.0                # desired speed truncation, lower [m/s]
  v0_max: 40.0                # desired speed truncation, upper [m/s]
  headway_median: 0.55        # median per-driver desired time headway T (lognormal) [s]
  headway_sigma_ln: 0.35      # log-s.d. of T [-]
  headway_min: 0.3            # lower truncation of T [s]
  jam_gap: 2.0                # IDM bumper-to-bumper jam distance s0 [m]
  acc_max: 2.0                # IDM maximum acceleration a [m/s^2]
  comfort_brake: 4.0          # IDM comfortable deceleration b [m/s^2]
  acc_limit: 6.0              # clip of the executed acceleration [m/s^2]
  noise_sd: 0.3               # stationary s.d. of the acceleration noise [m/s^2]
  noise_tau: 1.0              # correlation time of the acceleration noise [s]
  lc_decision_period: 1.0     # time between a driver's lane-change decisions [s]
  lc_politeness: 0.1          # MOBIL politeness [-]
  lc_min_gain: 0.2            # MOBIL incentive threshold [m/s^2]
  lc_max_braking: 3.0         # MOBIL safety limit on the new follower's braking [m/s^2]
  lc_gain_scale: 1.0          # gain at which the lane-change probability saturates [m/s^2]
  lc_prob_max: 0.015          # lane-change probability per decision at full gain [-]
  lc_leader_range: 120.0      # no lane change without a same-lane leader within this distance [m]
  lc_min_speed: 22.0          # no lane change below this speed [m/s]
  spawn_cf_share: 0.6823141   # share of car-following spawns [-]
  spawn_ff_gap_min: 120.0     # free-flow spawn gap, lower bound [m]
  spawn_ff_gap_span: 50.0     # free-flow spawn gap, uniform span [m]
metrics:                      # per-episode metric parameters; see docs/sim.md
  rss_rho: 0.1                # RSS response time [s]
  rss_accel: 5.0              # RSS max acceleration during the response a1 [m/s^2]
  rss_brake_min: 5.0          # RSS min braking of the rear car a2 [m/s^2]
  rss_brake_max: 5.0          # RSS max braking of the front car a3 [m/s^2]
  sandwich_headway: 1.0       # "close" = bumper gap below this time headway of the following car [s]
  sandwich_min_gap: 5.0       # ... or below this gap [m]
