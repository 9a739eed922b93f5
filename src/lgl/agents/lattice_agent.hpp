// The plain Lattice baseline: the same lattice planner and tracking as LGL+Lattice, in the default region.
#pragma once

#include <optional>
#include <vector>

#include "lgl/agents/agent.hpp"
#include "lgl/agents/emergency.hpp"
#include "lgl/planning/lattice.hpp"
#include "lgl/planning/pure_pursuit.hpp"
#include "lgl/planning/sampling_region.hpp"

namespace lgl::agents {

/// Parameters: the lattice, pursuit, emergency and obstacle ranges mirror LglAgentParams (the paper:
/// "all hyper-parameters the same as the one used by LGL, but with a default sample area").
struct LatticeAgentParams {
  planning::DefaultRegionParams region;  ///< the default area (its road is replaced by the observed one)
  planning::LatticeParams lattice;
  planning::PurePursuitParams pursuit;
  EmergencyParams emergency;             ///< used when the lattice finds nothing (counted as no_trajectory)
  double obstacle_front_range = 200.0;   ///< [m]
  double obstacle_rear_range = 100.0;    ///< [m]
  /// Pure pursuit follows the trajectory at observation time + this share of the observation's
  /// command_period (1/30 s at 15 Hz): the command is held for that period, so the reference at its
  /// middle is used. Tracking at the plan's first point would return its initial acceleration, which is
  /// the last command (the plan starts from it): a fixed point that holds the acceleration constant.
  double control_preview_share = 0.5;  ///< [-], in [0, 1]
};

/// Pure pursuit of `trajectory` at time t_now + preview, from the car's position predicted to that time
/// at its current speed and heading (speed and steering as observed). Why: the reference at t_now +
/// preview lies v * preview ahead of the car's position at t_now, so comparing the two made the
/// position term of the speed loop add k_position * v * preview (1 m/s^2 at 30 m/s) to every command;
/// each cycle re-plans from the speed reached, so the ego crept above the plan (to 32.5 m/s while
/// every plan decelerated to 30 m/s, seed 6).
[[nodiscard]] planning::ControlCommand pursue_with_preview(const planning::BicycleState& car,
                                                           const planning::Trajectory& trajectory,
                                                           double t_now, double preview,
                                                           const planning::PurePursuitParams& params);

class LatticeAgent final : public Agent {
 public:
  explicit LatticeAgent(LatticeAgentParams params = {});
  void reset() override;
  sim::EgoCommand act(const sim::Observation& observation) override;
  [[nodiscard]] std::string_view name() const override { return "lattice"; }

 private:
  LatticeAgentParams params_;
  std::optional<planning::LatticePlanner> planner_;
  std::optional<planning::DefaultRegion> region_;
  sim::Road road_;
  planning::Trajectory trajectory_;
  planning::Trajectory scratch_;
  bool has_trajectory_ = false;
  std::vector<planning::Obstacle> obstacles_;
};

}  // namespace lgl::agents
