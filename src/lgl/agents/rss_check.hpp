// Checks of a planned trajectory: RSS rule R0 (the RSS distance to every car ahead in the ego's lane), and the
// standoff behind stopped cars for a trajectory held on fallback cycles.
#pragma once

#include <span>

#include "lgl/guidance/area.hpp"
#include "lgl/htsl/model.hpp"
#include "lgl/planning/lattice.hpp"
#include "lgl/planning/trajectory.hpp"
#include "lgl/sim/observation.hpp"

namespace lgl::agents {

/// True if at every point of `trajectory` after the first, every obstacle (predicted at constant
/// velocity) that is ahead of the ego on a lane the ego's body overlaps has a bumper gap of at least
/// rss(front = obstacle, rear = ego at the point's speed) + extra_gap [m] (a margin for tracking
/// errors and the leader's deviation from constant speed). A car that already breaks it at the first
/// point (a cut-in) is exempt while its margin (gap - rss) does not shrink. Why: the guidance area
/// bounds only the end state (t in [t_min, t_max]); R0 must also hold on the way there, e.g. while
/// leaving a lane behind a slower car. With `exempt_cut_ins` false no car is exempt and the first
/// point is checked too (strict: used before holding an old trajectory). An exempt car's margin must
/// grow back linearly to 0 within `recover_time` [s] (a large value: merely must not shrink).
bool keeps_rss_front(std::span<const planning::TrajectoryPoint> points, std::span<const planning::Obstacle> obstacles,
                     const sim::Road& road, const htsl::RssParams& rss, double ego_length, double ego_width,
                     double extra_gap = 0.0, bool exempt_cut_ins = true, double recover_time = 1e9);
/// The same for a whole trajectory.
inline bool keeps_rss_front(const planning::Trajectory& trajectory, std::span<const planning::Obstacle> obstacles,
                            const sim::Road& road, const htsl::RssParams& rss, double ego_length, double ego_width,
                            double extra_gap = 0.0, bool exempt_cut_ins = true, double recover_time = 1e9) {
  return keeps_rss_front(std::span<const planning::TrajectoryPoint>(trajectory.points), obstacles, road, rss,
                         ego_length, ego_width, extra_gap, exempt_cut_ins, recover_time);
}

/// keeps_rss_front (cut-ins exempt) as the lattice's validator, so that it returns its cheapest trajectory
/// that keeps R0 on the way. Holds the obstacles' span: they must outlive the planning call.
class RssFrontValidator final : public planning::TrajectoryValidator {
 public:
  RssFrontValidator(std::span<const planning::Obstacle> obstacles, const sim::Road& road, const htsl::RssParams& rss,
                    double ego_length, double ego_width, double extra_gap, double recover_time)
      : obstacles_(obstacles), road_(road), rss_(rss), ego_length_(ego_length), ego_width_(ego_width),
        extra_gap_(extra_gap), recover_time_(recover_time) {}
  [[nodiscard]] bool valid(std::span<const planning::TrajectoryPoint> points) const override {
    return keeps_rss_front(points, obstacles_, road_, rss_, ego_length_, ego_width_, extra_gap_, true, recover_time_);
  }

 private:
  std::span<const planning::Obstacle> obstacles_;
  sim::Road road_;
  htsl::RssParams rss_;
  double ego_length_, ego_width_;  // [m]
  double extra_gap_;               // [m]
  double recover_time_;            // [s]
};

/// The smallest R0 margin, bumper gap - rss(front = car, rear = ego) [m], over the cars ahead on a lane
/// the ego's body overlaps, after `dt` [s] with the ego at constant acceleration `accel` [m/s^2] and the
/// cars at constant velocity; +inf if there is none. Used as a last-line shield on the command.
double rss_front_margin_after(const sim::Observation& obs, double accel, double dt, const htsl::RssParams& rss);

/// The smallest margin behind the ego, bumper gap - rss(front = ego, rear = car) [m], over the cars behind it
/// on a lane its body overlaps, now; +inf if there is none. Negative: a follower that could not stop if the
/// ego braked at a_brake_max.
double rss_rear_margin(const sim::Observation& obs, const htsl::RssParams& rss);

/// True unless `held` (times from now, the ego at its first point) ends, still moving (faster than
/// standoff.stopped_speed), deeper inside the standoff behind a stopped car ahead on the lane it ends in
/// than the ego is now (than the standoff itself, for a car not ahead on the ego's current lane). Why: the
/// guidance area has no room there (the ego cannot keep the standoff), and creeping on along the old plan at
/// its end speed only leaves less room to pull out around the car later (docs/agents.md "Standoff behind
/// stopped cars"). A plan that stops may be held to its end, and a pull-out that ends beside or past the car
/// on the next lane is not held back. Cars are predicted at constant velocity.
bool keeps_standoff(const planning::Trajectory& held, std::span<const planning::Obstacle> obstacles,
                    const sim::Observation& obs, const guidance::Standoff& standoff, double ego_length);

}  // namespace lgl::agents
