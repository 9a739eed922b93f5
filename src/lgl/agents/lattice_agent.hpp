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

/// Pure pursuit of `trajectory` at time t_now + preview, from the car's state predicted to that time
/// with its last command held: position and speed advanced at `car.acceleration` along its heading
/// (steering as observed). Why: the reference at t_now + preview is compared with the car at that time.
/// Compared with the car's position at t_now, the position term added k_position * v * preview
/// (1 m/s^2 at 30 m/s) to every command, and the ego crept above the plan (to 32.5 m/s while every
/// plan decelerated to 30 m/s, seed 6). Compared with its speed at t_now, the speed term added
/// k_speed * a * preview: each plan starts at the last command's acceleration, so while braking at
/// -8 m/s^2 that extra braking cancelled the rise the plan asked for, and the ego braked on to a
/// standstill under plans that all ended at 15-22 m/s (seed 47 at density 1.0, docs/agents.md).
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
