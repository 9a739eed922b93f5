// The IDM+MOBIL baseline: the ego driven like HighwayEnv's IDMVehicle traffic, with a 30 m/s target.
#pragma once

#include "lgl/agents/agent.hpp"
#include "lgl/sim/dynamics.hpp"

namespace lgl::agents {

/// HighwayEnv IDMVehicle constants (sim::IdmParams: a = 3, b = -5, s0 = 10 m, T = 1.5 s, politeness 0,
/// min gain 0.2 m/s^2, max imposed braking 2 m/s^2, decision every 1 s), exponent 4, target 30 m/s.
struct IdmMobilParams {
  sim::IdmParams idm;
  double delta = 4.0;          ///< IDM exponent [-]
  double target_speed = 30.0;  ///< desired speed [m/s] (paper: target speed 30 m/s)
};

/// Longitudinal IDM behind the current lane's leader (and the target lane's during a change, the
/// smaller acceleration wins, as IDMVehicle.act); MOBIL lane choice every lane_change_delay seconds;
/// HighwayEnv lane-keeping steering to the target lane. The other cars' desired speeds are not
/// observable: MOBIL evaluates them with v0 = their current speed (documented approximation).
class IdmMobilAgent final : public Agent {
 public:
  explicit IdmMobilAgent(IdmMobilParams params = {});
  void reset() override;
  sim::EgoCommand act(const sim::Observation& observation) override;
  [[nodiscard]] std::string_view name() const override { return "idm-mobil"; }

 private:
  bool mobil(const sim::Observation& obs, int lane) const;
  IdmMobilParams params_;
  int target_lane_ = -1;
  double timer_ = 0.0;       // time since the last lane-change decision [s]
  double last_time_ = -1.0;  // observation time of the last act() [s]; < 0: none yet
};

}  // namespace lgl::agents
