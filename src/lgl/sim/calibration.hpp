// Traffic statistics of the simulator, measured against the public NDE targets (calibration of `nde`).
#pragma once

#include <cstdint>

#include "lgl/sim/simulator.hpp"

namespace lgl::sim {

/// Public NDE / highD targets (docs/sim.md gives sources).
struct TrafficTargets {
  double speed_mean = 30.05;       ///< NDE speed pmf mean [m/s]
  double speed_sd = 3.48;          ///< NDE speed pmf s.d. [m/s]
  double headway_p25 = 0.80;       ///< NDE CF gap/v quartiles [s]
  double headway_p50 = 1.14;       ///< [s]
  double headway_p75 = 1.78;       ///< [s]
  double lc_per_veh_km_lo = 0.066; ///< NDE OL table: 0.033 LC/km per side, both sides [1/km]
  double lc_per_veh_km_hi = 0.12;  ///< highD: 5,600 LC / 45,000 veh-km [1/km]
};

/// Measured statistics over the other vehicles (never the ego), sampled every frame after a warm-up.
struct TrafficStats {
  long speed_samples = 0;
  double speed_mean = 0.0;        ///< [m/s]
  double speed_sd = 0.0;          ///< [m/s]
  long headway_samples = 0;       ///< car-following samples: same-lane leader, bumper gap <= 115 m
  double headway_p25 = 0.0;       ///< quartiles of bumper gap / own speed [s]
  double headway_p50 = 0.0;       ///< [s]
  double headway_p75 = 0.0;       ///< [s]
  double vehicle_km = 0.0;        ///< distance driven by the measured vehicles [km]
  long lane_changes = 0;          ///< lane-index changes of the measured vehicles
  double lc_per_veh_km = 0.0;     ///< [1/km]
  int episodes = 0;
  int ego_crashes = 0;
  double traffic_crash_share = 0.0;  ///< share of other vehicles crashed at episode end [-]
  /// Executed acceleration of the measured vehicles, (v_k - v_{k-1}) * simulation_frequency (exact for the
  /// Euler step), over frames after the warm-up: its s.d. [m/s^2] and the correlation of consecutive
  /// frames' values [-] (the OU noise alone: noise_sd and exp(-dt / noise_tau)).
  long accel_samples = 0;
  double accel_sd = 0.0;
  double accel_lag1_corr = 0.0;
};

/// Run `episodes` episodes (seeds seed0, seed0+1, ...) with the ego on idm_lane_keeping_command and
/// measure the traffic after `warmup` [s].
TrafficStats measure_traffic(const SimConfig& config, int episodes, std::uint64_t seed0, double warmup = 5.0);

}  // namespace lgl::sim
