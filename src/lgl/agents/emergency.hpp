// The emergency policy every agent falls back to: IDM following of the current lane's leader, no lane change.
#pragma once

#include "lgl/guidance/area.hpp"
#include "lgl/htsl/model.hpp"
#include "lgl/sim/observation.hpp"
#include "lgl/sim/simulator.hpp"

namespace lgl::agents {

/// The authors' fallback (`plan_without_model`, prototype §1.2), as implemented by the simulator layer
/// (sim::idm_lane_keeping_command): HighwayEnv IDM (a = 3, b = -5, s0 = 10 m centre gap, T = 1.5 s,
/// delta = 4) behind the leader in the ego's lane, HighwayEnv lane keeping on the current lane; with two
/// guards for a standstill, where HighwayEnv's laws misbehave: the ego never reverses (IDM brakes on at
/// v = 0 when a stopped car is closer than s0, and a HighwayEnv vehicle then backs up), and it steers
/// as if moving at `steering_speed_floor` at least (the lane-keeping law divides by the speed: near
/// v = 0 any lateral error gives full lock, with the wrong sign when reversing). Behind a stopped leader
/// it also stops farther back: IDM's s0 grows from HighwayEnv's 10 m centre to centre (leader at
/// standoff.blend_speed or faster) linearly to standoff.gap plus the two half lengths (leader at
/// standoff.stopped_speed or slower; 30 m for 5 m cars), so that the lattice can pull out around the
/// leader afterwards (as the guidance area's GuidanceParams::standoff; docs/agents.md "Standoff behind
/// stopped cars"). A leader counts as stopped as much as the most stopped car up to `queue_range` ahead of it
/// on the ego's lane: it is about to join that queue, and the ego, which followed it at IDM's 10 m, stopped
/// too close behind it to pull out (a lane change from a standstill needs 13-16 m).
struct EmergencyParams {
  double target_speed = 30.0;          ///< IDM desired speed [m/s]
  double steering_speed_floor = 5.0;   ///< lower bound of the speed in the steering law [m/s]
  guidance::Standoff standoff;         ///< IDM's s0 behind a stopped leader (gap bumper to bumper)
  /// A stopped car at most this far ahead of the leader (centre to centre) on the ego's lane makes the leader
  /// count as stopped for the standoff [m]; 0: the leader's own speed only (docs/agents.md, "Queues").
  double queue_range = 30.0;
};

/// Throws std::invalid_argument naming the field unless target_speed is finite, steering_speed_floor > 0,
/// queue_range is finite and >= 0 and the standoff is valid (guidance::validate(Standoff)).
void validate(const EmergencyParams& params);

/// `acceleration`, raised so that an ego at `speed` [m/s] stops within `period` [s] at most (and comes
/// back to 0 if moving backwards): the ego never reverses on a highway [m/s^2]. Throws
/// std::invalid_argument unless period is finite and > 0 (e.g. a hand-made Observation's command_period).
[[nodiscard]] double without_reversing(double acceleration, double speed, double period);

/// The emergency command for this observation (held for its command_period).
sim::EgoCommand emergency_command(const sim::Observation& observation, const EmergencyParams& params = {});

/// `acceleration` [m/s^2], raised to -rss.a_brake_min while the ego keeps the RSS distance to every car ahead
/// on a lane its body overlaps (R0 margin >= 0, rss_front_margin_after) and a car behind it is inside its own
/// RSS distance to the ego (rss_rear_margin < 0). Why: RSS's proper response of a rear car is braking at
/// a_brake_min, which avoids a leader braking at up to a_brake_max, while a follower is only expected to
/// cope with a leader braking at a_brake_max; harder braking then buys no safety ahead and risks the car
/// behind (density 2.0, seed 65: IDM braked at -10 m/s^2 for the standoff behind a slow car 18 m ahead and
/// was rear-ended). Otherwise the command is unchanged: without a close follower IDM's harder braking keeps
/// R0 better (capping it always gave more R0 frames over 200 episodes at density 2.0).
[[nodiscard]] double rss_capped_braking(const sim::Observation& observation, double acceleration,
                                        const htsl::RssParams& rss);

}  // namespace lgl::agents
