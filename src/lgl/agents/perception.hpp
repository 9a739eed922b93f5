// Conversions from the simulator's Observation to what the layers consume (HTSL cars, planner obstacles).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "lgl/htsl/model.hpp"
#include "lgl/planning/trajectory.hpp"
#include "lgl/planning/vehicle_model.hpp"
#include "lgl/sim/observation.hpp"

namespace lgl::agents {

/// Throws lgl::InputError if `observation` is ill-formed, naming the car and the field ("observation: car 7:
/// speed is NaN"): a non-finite time, command period, road or ego command, a vehicle with a non-finite x, y,
/// heading or speed, a length or width that is not positive and finite, a lane outside the road, or two other
/// cars with one id. Every agent calls it first in act(): downstream, std::max(0.0, NaN) and std::min(best,
/// NaN) drop a NaN silently (a NaN speed became 0, the R0 shield skipped the car) and a NaN x fails every
/// "ahead of" comparison, so a car vanished or the command became NaN. Allocates nothing unless it throws.
void check_observation(const sim::Observation& observation);

/// HTSL id of a simulator vehicle: "ego" for the ego, "v<id>" for the others.
std::string car_id(const sim::VehicleState& vehicle, bool is_ego);

/// Every vehicle as an htsl::Car (ego first): lane = closest lane, s = x [m], v = speed * cos(heading)
/// (the speed along the road) [m/s], length [m]. Reuses `out`'s storage.
void to_htsl_cars(const sim::Observation& observation, std::vector<htsl::Car>& out);

/// The other vehicles with x in [ego.x - rear_range, ego.x + front_range] as planner obstacles.
void to_obstacles(const sim::Observation& observation, double front_range, double rear_range,
                  std::vector<planning::Obstacle>& out);

/// The ego as the planner's bicycle state (pose, speed, last applied command).
planning::BicycleState ego_bicycle(const sim::Observation& observation);

/// Index in observation.others of the nearest vehicle ahead (x >= ego x) on `lane`, if any.
std::optional<std::size_t> leader_in_lane(const sim::Observation& observation, int lane);
/// Index in observation.others of the nearest vehicle behind (x < ego x) on `lane`, if any.
std::optional<std::size_t> follower_in_lane(const sim::Observation& observation, int lane);

}  // namespace lgl::agents
