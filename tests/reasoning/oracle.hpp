// Brute-force reference for scenario reasoning, written from spec/htsl.md alone (not from the ASP code).
//
// Explicit states, transitions straight from the spec's rules, a memoised depth-first search over all
// scenarios up to H, and LTLf progression of the (grounded) preference formulas along each scenario.
#pragma once

#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "lgl/htsl/formula.hpp"
#include "lgl/htsl/model.hpp"

namespace oracle {

using lgl::htsl::Action;
using lgl::htsl::LogicalState;
using lgl::htsl::Scenario;

struct Problem {
  Scenario s0;                                        ///< one state
  lgl::htsl::FormulaPtr goal_phi;                     ///< phi of `F phi`, a state formula without occurs
  std::vector<lgl::htsl::Preference> prefs;           ///< at most 16
  std::map<std::string, std::vector<Action>> pred;    ///< predicted actions of other cars per step
  int horizon = 8;
};

/// One distinct (first ego action, S1) with every achievable (length, bitmask of satisfied preferences).
struct Outcome {
  Action action = Action::kKeep;
  LogicalState s1;
  std::set<std::pair<int, unsigned>> achievable;
  int min_length() const { return achievable.begin()->first; }
};

/// All goal-reaching outcomes, keyed by (ego action, S1 lanes, S1 classes).
std::map<std::vector<int>, Outcome> solve(const Problem& p);

/// The safe one-step successors (fallback), keyed as above; achievable holds (1, mask).
std::map<std::vector<int>, Outcome> one_step(const Problem& p);

/// Key of an (action, S1) pair as used by solve().
std::vector<int> key_of(Action a, const LogicalState& s1);

/// "" if `w` is a legal, safe scenario from p.s0 whose goal holds at its end and at no step 1..n-1;
/// otherwise what is wrong. `require_goal` = false checks only the transitions and safety.
std::string check_scenario(const Problem& p, const Scenario& w, bool require_goal = true);

/// Which witness to find for one class (a key_of): its length and the preference masks that are equally good.
struct WitnessQuery {
  int length = 0;
  std::set<unsigned> masks;
};

/// The witness the reasoner's fixed search order returns for each queried class (docs/reasoning.md, "Witness
/// order"), in one search: among the class's goal-reaching scenarios of `length` steps whose preference mask is
/// in `masks`, first the mask in which the preferences of positive utility hold, in index order (holding
/// first); then the least by the ego's actions step by step (dec_dist, cut_left, cut_right, inc_dist, keep),
/// then per step and per car that never moves by itself (in index order) whether D(ego, c) changed (changed
/// first), then per step and per other pair with a moving car (i < j, in order) the class D(i, j) (lowest
/// first). A class with no such scenario is left out.
std::map<std::vector<int>, Scenario> first_witnesses(const Problem& p, const std::map<std::vector<int>, WitnessQuery>& queries);

/// Preference mask of a finite scenario, by the oracle's own progression.
unsigned preference_mask(const Problem& p, const Scenario& w);

}  // namespace oracle
