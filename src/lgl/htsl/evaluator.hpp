// Reference evaluation of HTSL formulas on a finite logical scenario (LTLf semantics of the spec).
#pragma once

#include <cstddef>
#include <vector>

#include "lgl/htsl/formula.hpp"
#include "lgl/htsl/model.hpp"

namespace lgl::htsl {

/// Most quantifier bodies one holds() call evaluates (every binding of every quantifier, at every step it
/// is evaluated at) before it throws: a fraction of a second.
inline constexpr long long kMaxQuantifierAssignments = 5'000'000;

/// Does `f` hold at step `step` (0..n) of `sc`? Finite-trace semantics: X is false at the last step,
/// F/G range over steps step..n, U is the strong until over [step, n], occurs(c, a) is false at n.
/// Car variables range over sc.cars, lane variables over 0..M-1, distance variables over -2..2,
/// action variables over the five actions; leftmost = 0, rightmost = M-1.
/// Throws lgl::InputError for a car constant not in sc.cars (naming it), a step beyond n, a free
/// variable, an ill-formed scenario, or more than kMaxQuantifierAssignments quantifier bindings.
bool holds(const Formula& f, const Scenario& sc, std::size_t step = 0);

/// U_pref: the sum of the utilities of the preferences whose formula holds at step 0 of `sc`.
int preference_utility(const std::vector<Preference>& prefs, const Scenario& sc);

}  // namespace lgl::htsl
