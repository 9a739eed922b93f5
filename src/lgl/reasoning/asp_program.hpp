// Compiles a reasoning problem (snapshot, action model, safety, goal, preferences) to incremental ASP text.
//
// Parts (grounded by the reasoner in this order: base, state(0); then per horizon n = 1..H:
// step(n), state(n), [first if n == 1], check(n)):
//   base      facts of S0, domains, predictions, #show
//   state(t)  everything about snapshot t alone: dist/4 view, sign-order rule, HTSL state formulas
//   step(t)   actions at t-1, transition S_{t-1} -> S_t, safety R0-R3 and C
//   first     #project onto the ego's first action and S1
//   check(n)  external query(n) (true only while n is the horizon), the goal F phi at n and not before,
//             temporal (horizon-dependent) HTSL subformulas over 0..n, satisfied preferences psat(K,n)
// Car i of the snapshot is the number i (0 = ego) in the program.
#pragma once

#include <string>
#include <vector>

#include "lgl/reasoning/reasoner.hpp"

namespace lgl::reasoning {

struct AspProgram {
  std::string base, state, step, first, check;
  std::vector<int> pref_utility;  ///< utility of preference K (psat(K, n))
  /// All parts with their #program headers, as --print-program shows them.
  std::string full_text() const;
};

/// Builds the program. `goal` must already be validated (`F phi`). Throws lgl::InputError for unknown
/// car ids, free variables and formulas the compiler cannot handle.
AspProgram compile_program(const ReasoningProblem& problem, const htsl::Formula& goal);

}  // namespace lgl::reasoning
