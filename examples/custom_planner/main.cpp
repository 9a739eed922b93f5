// lgl's Logical Guidance Layer in front of a planner that is not lgl's: the layer reasons over the logical
// scenarios and hands over a guidance area; this file's own planner (constant acceleration, a straight
// lane change) keeps only the end states inside it. The paper's claim that the layer plugs into other
// planners, as a user would do it (docs/library.md).
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "lgl/evaluation/evaluator.hpp"
#include "lgl/guidance/area.hpp"
#include "lgl/htsl/model.hpp"
#include "lgl/htsl/parser.hpp"
#include "lgl/reasoning/reasoner.hpp"
#include "lgl/util/error.hpp"

namespace {

// The user's planner: an end state after `t` [s] at constant acceleration `a` [m/s^2] from (s0, v0) on the
// lateral position `l` [m] (lane centre) of the target lane.
struct EndState {
  double t, s, l, v, a;
};

std::optional<EndState> plan_inside(const lgl::guidance::GuidanceArea& area, double s0, double v0) {
  std::optional<EndState> best;
  for (double t = 1.0; t <= 4.0; t += 0.5)
    for (double a = -4.0; a <= 2.0; a += 0.25) {
      const double v = v0 + a * t;
      const EndState e{t, s0 + v0 * t + 0.5 * a * t * t, area.l_center(), v, a};
      if (v < 0.0 || !area.contains(e.t, e.s, e.l, e.v)) continue;
      if (!best || e.v > best->v || (e.v == best->v && e.t < best->t)) best = e;  // fastest, then soonest
    }
  return best;
}

}  // namespace

int main() try {
  using namespace lgl;
  // What the user's perception sees: id, lane (0 = leftmost), s [m], v [m/s], length [m].
  const int lanes = 3;
  const std::vector<htsl::Car> cars{{"ego", 1, 0.0, 25.0, 5.0},
                                    {"front", 1, 40.0, 20.0, 5.0},
                                    {"left", 0, 60.0, 22.0, 5.0},
                                    {"right_rear", 2, -15.0, 27.0, 5.0}};
  const htsl::RssParams rss;  // the paper's RSS parameters

  // 1. The logical snapshot, 2. the reasoning (default goal: overtake all), with one preference.
  reasoning::ReasoningProblem problem;
  problem.snapshot = htsl::make_snapshot(htsl::select_cars(cars, lanes), lanes, rss);
  problem.preferences = htsl::parse_preferences("1 : F G on(ego, rightmost)", "example");
  reasoning::Reasoner reasoner({/*horizon*/ 12, /*time_budget [s]*/ 0.0, /*w1*/ 1.0, /*w2*/ 1.0, /*w3*/ 0.0});
  const reasoning::ReasoningResult result = reasoner.solve(problem);
  std::printf("reasoning: %s, %zu next snapshots\n", reasoning::to_string(result.status), result.candidates.size());

  // 3. The ranking, where a candidate whose guidance area the user's planner cannot use is discarded.
  std::vector<std::optional<guidance::GuidanceArea>> areas(result.candidates.size());
  const evaluation::ConsistencyFn usable = [&](const reasoning::Candidate& c, std::size_t i) -> std::optional<double> {
    // 4. The guidance area of this next snapshot, at the observation time 0 s.
    areas[i].emplace(guidance::compute_area(cars, problem.snapshot.cars, c.next, 0.0, rss));
    if (areas[i]->empty() || !plan_inside(*areas[i], cars[0].s, cars[0].v)) return std::nullopt;
    return 0.0;  // U_cons: no previous cycle here
  };
  const int best = evaluation::select_best(result.candidates, evaluation::evaluation_params(reasoner.params()), usable);
  if (best < 0) {
    std::printf("no usable next snapshot: fall back to the user's emergency policy\n");
    return 0;
  }
  const reasoning::Candidate& chosen = result.candidates[static_cast<std::size_t>(best)];
  const EndState e = *plan_inside(*areas[static_cast<std::size_t>(best)], cars[0].s, cars[0].v);
  std::printf("chosen: %s to lane %d, %d steps to the goal, utility %.1f\n", htsl::to_string(chosen.action).data(),
              chosen.next.lane[0], chosen.length, chosen.utility);
  std::printf("plan: t = %.1f s, s = %.1f m, l = %.1f m, v = %.1f m/s (a = %.2f m/s^2)\n", e.t, e.s, e.l, e.v, e.a);
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "custom_planner: %s\n", e.what());
  return 1;
}
