#include "lgl/agents/idm_mobil_agent.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>

#include "lgl/agents/perception.hpp"

namespace lgl::agents {

IdmMobilAgent::IdmMobilAgent(IdmMobilParams params) : params_(params) {}

void IdmMobilAgent::reset() {
  target_lane_ = -1;
  timer_ = 0.0;
  last_time_ = -1.0;
  counters_ = {};
  step_ = {};
}

// HighwayEnv IDMVehicle.mobil with the observation (politeness terms included for p != 0).
bool IdmMobilAgent::mobil(const sim::Observation& obs, int lane) const {
  const auto& p = params_.idm;
  auto acc = [&](double v, double v0, const sim::VehicleState* front, double x_rear) {
    if (!front) return sim::idm_acceleration(p, params_.delta, v, v0, false, 0.0, 0.0);
    return sim::idm_acceleration(p, params_.delta, v, v0, true, front->x - x_rear, v - front->vx());
  };
  const auto np = leader_in_lane(obs, lane);
  const auto nf = follower_in_lane(obs, lane);
  const sim::VehicleState* new_pre = np ? &obs.others[*np] : nullptr;
  const sim::VehicleState* new_fol = nf ? &obs.others[*nf] : nullptr;
  const sim::VehicleState& ego = obs.ego;
  const double v_ego = ego.vx();
  double new_fol_a = 0.0, new_fol_pred_a = 0.0;
  if (new_fol) {
    const double vf = new_fol->vx();
    new_fol_a = acc(vf, vf, new_pre, new_fol->x);
    new_fol_pred_a = acc(vf, vf, &ego, new_fol->x);
    if (new_fol_pred_a < -p.lane_change_max_braking_imposed) return false;
  }
  const auto op = leader_in_lane(obs, ego.lane);
  const auto of = follower_in_lane(obs, ego.lane);
  const sim::VehicleState* old_pre = op ? &obs.others[*op] : nullptr;
  const double self_pred_a = acc(v_ego, params_.target_speed, new_pre, ego.x);
  const double self_a = acc(v_ego, params_.target_speed, old_pre, ego.x);
  double old_fol_a = 0.0, old_fol_pred_a = 0.0;
  if (of) {
    const sim::VehicleState& f = obs.others[*of];
    const double vf = f.vx();
    old_fol_a = acc(vf, vf, &ego, f.x);
    old_fol_pred_a = acc(vf, vf, old_pre, f.x);
  }
  const double gain = self_pred_a - self_a +
                      p.politeness * (new_fol_pred_a - new_fol_a + old_fol_pred_a - old_fol_a);
  return gain >= p.lane_change_min_acc_gain;
}

sim::EgoCommand IdmMobilAgent::act(const sim::Observation& obs) {
  check_observation(obs);
  const auto start = std::chrono::steady_clock::now();
  step_ = {};
  ++counters_.cycles;
  if (target_lane_ < 0 || target_lane_ >= obs.road.lanes) target_lane_ = obs.ego.lane;
  if (last_time_ >= 0.0) timer_ += obs.time - last_time_;
  last_time_ = obs.time;
  // Lane choice (IDMVehicle.change_lane_policy): only when no change is under way, every delay seconds.
  if (target_lane_ == obs.ego.lane && timer_ > params_.idm.lane_change_delay) {
    timer_ = 0.0;
    // Left, then right, and the last lane that passes wins (no break): where both pass HighwayEnv goes
    // right, as this repo's IDM traffic does (SimMobil.HandComputedIncentive). No change below 1 m/s.
    int chosen = -1;
    for (int side : {-1, 1}) {
      const int lane = obs.ego.lane + side;
      if (lane < 0 || lane >= obs.road.lanes || std::abs(obs.ego.speed) < 1.0) continue;
      if (mobil(obs, lane)) chosen = lane;
    }
    if (chosen >= 0) {
      target_lane_ = chosen;
      ++counters_.lane_change_commands;
    }
  }
  // Longitudinal: IDM behind the current lane's leader, and the target lane's during a change.
  const double v = obs.ego.vx();
  auto follow = [&](int lane) {
    const auto leader = leader_in_lane(obs, lane);
    if (!leader) return sim::idm_acceleration(params_.idm, params_.delta, v, params_.target_speed, false, 0.0, 0.0);
    const sim::VehicleState& f = obs.others[*leader];
    return sim::idm_acceleration(params_.idm, params_.delta, v, params_.target_speed, true, f.x - obs.ego.x, v - f.vx());
  };
  double acc = follow(obs.ego.lane);
  if (target_lane_ != obs.ego.lane) acc = std::min(acc, follow(target_lane_));
  acc = std::clamp(acc, -params_.idm.acc_max, params_.idm.acc_max);
  const double steer = sim::lane_steering_control(obs.ego.y, obs.ego.heading, obs.ego.speed,
                                                  obs.road.lane_center_y(target_lane_), obs.ego.length);
  step_.target_lane = target_lane_;
  counters_.cycle_ms.push_back(ms_since(start));
  return sim::EgoCommand::continuous(acc, steer);
}

}  // namespace lgl::agents
