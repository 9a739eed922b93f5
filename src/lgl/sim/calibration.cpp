// Measurement of traffic statistics for the NDE calibration.
#include "lgl/sim/calibration.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "lgl/sim/controllers.hpp"

namespace lgl::sim {

namespace {
double quantile(std::vector<double>& xs, double q) {
  if (xs.empty()) return 0.0;
  const auto k = static_cast<std::size_t>(std::floor(q * static_cast<double>(xs.size() - 1)));
  std::nth_element(xs.begin(), xs.begin() + static_cast<std::ptrdiff_t>(k), xs.end());
  return xs[k];
}
}  // namespace

TrafficStats measure_traffic(const SimConfig& config, int episodes, std::uint64_t seed0, double warmup) {
  SimConfig cfg = config;
  cfg.policy_frequency = cfg.simulation_frequency;
  Simulator sim(cfg);
  TrafficStats st;
  double sum = 0.0, sum2 = 0.0;
  std::vector<double> headways;
  Observation obs;
  double crashed_share_sum = 0.0;
  // executed accelerations: sums for the s.d. and for the lag-1 correlation of (previous, current) pairs
  double a_sum = 0.0, a_sum2 = 0.0;
  double p_sx = 0.0, p_sy = 0.0, p_sxx = 0.0, p_syy = 0.0, p_sxy = 0.0;
  long pairs = 0;
  std::vector<double> prev_speed, prev_acc;  // per vehicle; prev_acc NaN until one was measured
  for (int ep = 0; ep < episodes; ++ep) {
    sim.reset(seed0 + static_cast<std::uint64_t>(ep));
    sim.observe(obs);
    prev_speed.resize(obs.others.size());
    for (std::size_t i = 0; i < obs.others.size(); ++i) prev_speed[i] = obs.others[i].speed;
    prev_acc.assign(obs.others.size(), std::nan(""));
    std::vector<double> x_at_warmup;
    std::vector<int> lane_prev;
    bool warm = false;
    while (!sim.done()) {
      sim.step(idm_lane_keeping_command(obs));
      sim.observe(obs);
      if (obs.time < warmup) {
        for (std::size_t i = 0; i < obs.others.size(); ++i) prev_speed[i] = obs.others[i].speed;
        continue;
      }
      const std::size_t n = obs.others.size();
      if (!warm) {
        warm = true;
        x_at_warmup.resize(n);
        lane_prev.resize(n);
        for (std::size_t i = 0; i < n; ++i) {
          x_at_warmup[i] = obs.others[i].x;
          lane_prev[i] = obs.others[i].lane;
        }
      }
      for (std::size_t i = 0; i < n; ++i) {
        const VehicleState& u = obs.others[i];
        const double a = (u.speed - prev_speed[i]) * cfg.simulation_frequency;
        prev_speed[i] = u.speed;
        if (u.crashed) {
          prev_acc[i] = std::nan("");
          continue;
        }
        a_sum += a;
        a_sum2 += a * a;
        ++st.accel_samples;
        if (!std::isnan(prev_acc[i])) {
          p_sx += prev_acc[i];
          p_sy += a;
          p_sxx += prev_acc[i] * prev_acc[i];
          p_syy += a * a;
          p_sxy += prev_acc[i] * a;
          ++pairs;
        }
        prev_acc[i] = a;
        sum += u.speed;
        sum2 += u.speed * u.speed;
        ++st.speed_samples;
        if (u.lane != lane_prev[i]) ++st.lane_changes;
        lane_prev[i] = u.lane;
        // Same-lane leader among all vehicles (the ego included as a leader).
        double best = INFINITY;
        double best_len = 5.0;
        auto consider = [&](const VehicleState& w) {
          if (&w == &u || w.lane != u.lane || w.x < u.x) return;
          if (w.x - u.x < best) {
            best = w.x - u.x;
            best_len = w.length;
          }
        };
        for (const VehicleState& w : obs.others) consider(w);
        consider(obs.ego);
        const double gap = best - (best_len + u.length) / 2.0;
        if (std::isfinite(best) && gap <= 115.0 && u.speed > 1.0) headways.push_back(gap / u.speed);
      }
    }
    if (warm)
      for (std::size_t i = 0; i < obs.others.size(); ++i) st.vehicle_km += (obs.others[i].x - x_at_warmup[i]) / 1000.0;
    long crashed = 0;
    for (const VehicleState& u : obs.others) crashed += u.crashed ? 1 : 0;
    crashed_share_sum += obs.others.empty() ? 0.0 : static_cast<double>(crashed) / static_cast<double>(obs.others.size());
    st.ego_crashes += sim.crashed() ? 1 : 0;
    ++st.episodes;
  }
  if (st.speed_samples > 0) {
    st.speed_mean = sum / static_cast<double>(st.speed_samples);
    st.speed_sd = std::sqrt(std::max(0.0, sum2 / static_cast<double>(st.speed_samples) - st.speed_mean * st.speed_mean));
  }
  if (st.accel_samples > 0) {
    const double n = static_cast<double>(st.accel_samples), mean = a_sum / n;
    st.accel_sd = std::sqrt(std::max(0.0, a_sum2 / n - mean * mean));
  }
  if (pairs > 0) {
    const double n = static_cast<double>(pairs), mx = p_sx / n, my = p_sy / n;
    const double var = (p_sxx / n - mx * mx) * (p_syy / n - my * my);
    st.accel_lag1_corr = var > 0.0 ? (p_sxy / n - mx * my) / std::sqrt(var) : 0.0;
  }
  st.headway_samples = static_cast<long>(headways.size());
  st.headway_p25 = quantile(headways, 0.25);
  st.headway_p50 = quantile(headways, 0.50);
  st.headway_p75 = quantile(headways, 0.75);
  st.lc_per_veh_km = st.vehicle_km > 0 ? static_cast<double>(st.lane_changes) / st.vehicle_km : 0.0;
  st.traffic_crash_share = st.episodes > 0 ? crashed_share_sum / st.episodes : 0.0;
  return st;
}

}  // namespace lgl::sim
