#include "lgl/agents/lattice_agent.hpp"

#include <chrono>
#include <cmath>
#include <utility>

#include "lgl/agents/perception.hpp"
#include "lgl/util/param_check.hpp"

namespace lgl::agents {

planning::ControlCommand pursue_with_preview(const planning::BicycleState& car,
                                             const planning::Trajectory& trajectory, double t_now,
                                             double preview, const planning::PurePursuitParams& params) {
  planning::BicycleState ahead = car;
  // HighwayEnv's bicycle: the centre moves along heading + beta, beta = atan(tan(delta) / 2).
  const double beta = std::atan(0.5 * std::tan(car.steering));
  // A braking car stops rather than reverses within the preview (the simulator's car does not reverse either
  // under the agents' commands, without_reversing): advance it to its stop at most.
  const double moving = car.acceleration < 0.0 && car.speed >= 0.0
                            ? std::min(preview, car.speed / -car.acceleration)
                            : preview;
  const double travel = (car.speed + 0.5 * car.acceleration * moving) * moving;
  ahead.x += travel * std::cos(car.heading + beta);
  ahead.y += travel * std::sin(car.heading + beta);
  ahead.speed = car.speed + car.acceleration * moving;
  return planning::pure_pursuit(ahead, trajectory, t_now + preview, params);
}

LatticeAgent::LatticeAgent(LatticeAgentParams params) : params_(std::move(params)) {
  validate(params_.emergency);
  require_share(params_.control_preview_share, "control_preview_share");
}

void LatticeAgent::reset() {
  has_trajectory_ = false;
  trajectory_.points.clear();
  counters_ = {};
  step_ = {};
}

sim::EgoCommand LatticeAgent::act(const sim::Observation& obs) {
  check_observation(obs);
  const auto start = std::chrono::steady_clock::now();
  step_ = {};
  ++counters_.cycles;
  if (!planner_ || road_.lanes != obs.road.lanes || road_.lane_width != obs.road.lane_width) {
    const planning::RoadGeometry road{obs.road.lanes, obs.road.lane_width};
    planner_.emplace(params_.lattice, road);
    planning::DefaultRegionParams rp = params_.region;
    rp.road = road;
    region_.emplace(rp);
    road_ = obs.road;
  }
  to_obstacles(obs, params_.obstacle_front_range, params_.obstacle_rear_range, obstacles_);
  planning::PlanRequest request;
  request.ego = planning::motion_state(ego_bicycle(obs), params_.lattice.ego_length);
  request.region = &*region_;
  request.obstacles = obstacles_;
  request.previous = has_trajectory_ ? &trajectory_ : nullptr;
  request.t_now = obs.time;
  ++counters_.planner_calls;
  sim::EgoCommand command;
  if (planner_->plan(request, scratch_).ok()) {
    std::swap(scratch_, trajectory_);
    has_trajectory_ = true;
    step_.trajectory = &trajectory_;
    step_.target_lane = planner_->road().lane_of_l(trajectory_.end.l);
    const planning::ControlCommand c = pursue_with_preview(ego_bicycle(obs), trajectory_, obs.time, params_.control_preview_share * obs.command_period, params_.pursuit);
    command = sim::EgoCommand::continuous(c.acceleration, c.steering);
  } else {
    has_trajectory_ = false;
    record_fallback(FallbackReason::kNoTrajectory);
    step_.target_lane = obs.ego.lane;
    command = emergency_command(obs, params_.emergency);
  }
  command.acceleration = without_reversing(command.acceleration, obs.ego.speed, obs.command_period);
  counters_.cycle_ms.push_back(ms_since(start));
  return command;
}

}  // namespace lgl::agents
