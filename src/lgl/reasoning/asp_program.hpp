// Compiles a reasoning problem (action model, safety, goal, preferences) to ASP text that is generic in S0.
//
// Parts, grounded once per problem shape (cars, lanes, horizon H, formulas, predictions) in one call:
//   base      domains, the S0 externals on0/2, d0/3, sd/3, the length choice end(n), live(t), #show
//   state(t)  t = 0..H: the sign-order rule, every HTSL subformula at t (temporal ones refer to t+1 and
//             end where live(t+1) is false), the goal (at the last step, not before)
//   step(t)   t = 1..H: actions at t-1, transition S_{t-1} -> S_t, safety R0-R3 and C (dead after end)
//   check     psat(K) (preference K holds at step 0), pu(V) (utility level), ok(N,V)
// The snapshot itself is `snapshot` (facts for the externals), used for printing only: the reasoner
// assigns the externals by assumptions. Car i of the snapshot is the number i (0 = ego).
#pragma once

#include <span>
#include <string>
#include <vector>

#include "lgl/reasoning/reasoner.hpp"

namespace lgl::reasoning {

struct AspProgram {
  std::string legend;    ///< comment: car numbers
  std::string base, state, step, check;
  std::string snapshot;  ///< S0 as facts over on0/2, d0/3, sd/3
  int horizon = 0;       ///< H [steps]
  std::vector<int> pref_utility;  ///< utility of preference K (psat(K))
  /// moves[i] != 0: car i may change distances (the ego, or a predicted inc_dist/dec_dist); d/4 atoms exist
  /// only for pairs with such a car, the other pairs are the time-free sd/3.
  std::vector<char> moves;
  /// lane_moves[i] != 0: car i may change lanes (the ego, or a predicted cut); acts[i] != 0: car i may do
  /// anything but keep (the ego, or any prediction). The others' lanes and actions are S0's and keep.
  std::vector<char> lane_moves, acts;
  /// Upper bound on the rule instances of the goal and the preferences over all H + 1 steps (the product of
  /// each rule's variable domains: cars, lanes, 5 classes, 5 actions), <= kMaxRuleInstances.
  double rule_instances = 0.0;
  /// Highest domain-heuristic level of the search order (<= kMaxHeuristicLevel).
  long long top_level = 0;
  /// Every scenario atom has a level of its own. False without the fixed order, or where the levels would
  /// pass kMaxHeuristicLevel and part of them (the predicted pairs' classes, then the class changes) is
  /// left to clasp (shapes with predictions, many cars and a long horizon): the witness may then depend
  /// on the call history.
  bool fixed_order_complete = false;
  /// All parts with their #program headers and the snapshot facts, as --print-program shows them.
  std::string full_text() const;
  /// The S0-independent text: programs with equal keys share one grounding.
  std::string shape_key() const;
};

/// Highest domain-heuristic level clasp keeps apart: it stores levels in 16 bits and clamps larger ones.
inline constexpr long long kMaxHeuristicLevel = 32767;

/// The steps of a prediction that play a part within `horizon`: the first min(size, horizon) (300,000 steps
/// past it took 8 s to compile). What compile_program and the shape's key read.
std::span<const htsl::Action> predicted_steps(const std::vector<htsl::Action>& actions, int horizon);

/// Builds the program. `goal` must already be validated (`F phi`). `fixed_order`: the search order that
/// makes witnesses independent of the call history (ReasoningParams::fixed_witness_order; without
/// preferences it is used either way). Throws lgl::InputError for unknown car ids, free variables and
/// formulas the compiler cannot handle.
AspProgram compile_program(const ReasoningProblem& problem, const htsl::Formula& goal, int horizon,
                           bool fixed_order = true);

}  // namespace lgl::reasoning
