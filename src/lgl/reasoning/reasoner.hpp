// Scenario reasoning: from one logical snapshot S0 to the distinct goal-reaching next snapshots S1 (clingo).
//
// The problem (spec/htsl.md) is compiled to an ASP program that is generic in S0 (see asp_program.hpp
// and docs/reasoning.md). It is grounded once per problem shape (cars, lanes, H, goal, preferences,
// predictions) with all steps 1..H and the scenario length as a choice, and kept: a call assumes S0
// and runs one solve. Every model must improve its (first ego action, S1) class, which a clause valid
// for that solve call enforces, so when the solver runs out of models the reasoner has, per class:
//   - the minimal length n,
//   - the best utility w1 * (-n) + w2 * U_pref over ALL lengths 1..H (a longer scenario may earn more
//     preference utility),
//   - one witness attaining it: the shortest among the equally good ones, then the first in a fixed order
//     (docs/reasoning.md, "Witness order"), independent of earlier calls.
// Candidates are listed in a canonical order: by the ego action, then S1 (lanes, then classes).
#pragma once

#include <chrono>
#include <cstddef>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "lgl/htsl/formula.hpp"
#include "lgl/htsl/model.hpp"

namespace lgl::reasoning {

/// Tuning of one reasoning call.
struct ReasoningParams {
  int horizon = 12;             ///< H: longest scenario considered [steps]
  double time_budget = 0.020;   ///< wall-clock budget of the solving in one call [s]; <= 0: none. Grounding a
                                ///< new shape (once per shape, see Reasoner::prepare) comes on top of it
  double w1 = 1.0;              ///< weight of U_effi = -length
  double w2 = 1.0;              ///< weight of U_pref
  double w3 = 0.0;              ///< weight of U_cons (used by the evaluation layer, not here)
  /// true: the search decides the scenario's atoms in a fixed order, so a class's witness is the first of its
  /// equally good scenarios in that order (spec), whatever the Reasoner solved before. false: with
  /// preferences clasp picks the actions and classes by activity, a faster search (the benchmark's Pf1..Pf5
  /// p99 10-45 % lower, docs/reasoning.md) whose witness may depend on earlier calls of the shape;
  /// without preferences the fixed order is used either way (it is as fast there).
  bool fixed_witness_order = true;
};

/// One reasoning problem: the observed snapshot and what to reach.
struct ReasoningProblem {
  htsl::Scenario snapshot;                         ///< S0: exactly one state, cars[0] == "ego"
  htsl::FormulaPtr goal;                           ///< `F phi`, phi a closed state formula; null: overtake all
  std::vector<htsl::Preference> preferences;       ///< `u : phi`, phi closed; earned when phi holds at step 0
  /// Predicted actions of other cars, per step (entry i is the action A_i). Steps beyond the vector
  /// and cars not listed do `keep`. The ego must not be listed.
  std::map<std::string, std::vector<htsl::Action>> predictions;
};

enum class ReasoningStatus {
  kGoal,      ///< candidates reach the goal within H
  kFallback,  ///< no scenario reaches the goal within H; candidates are the safe one-step successors
  kUnsat,     ///< not even a safe one-step successor exists
  kTimeout,   ///< the time budget ran out; candidates are those found so far (possibly none)
};
const char* to_string(ReasoningStatus status);

/// One distinct next snapshot S1 (with the ego action leading to it).
struct Candidate {
  htsl::Action action = htsl::Action::kKeep;  ///< the ego's first action A0(ego)
  htsl::LogicalState next;                    ///< S1
  int length = 0;                             ///< minimal length of a goal-reaching scenario through S1 [steps]
  double u_effi = 0.0;                        ///< -length of the witness
  int u_pref = 0;                             ///< preference utility of the witness
  double utility = 0.0;                       ///< w1 * u_effi + w2 * u_pref of the witness (best over all lengths)
  htsl::Scenario witness;                     ///< S0 .. S_n attaining `utility`
};

struct ReasoningStats {
  double ground_ms = 0.0;  ///< time spent grounding [ms]
  double solve_ms = 0.0;   ///< time spent solving, model extraction included [ms]
  double one_step_ms = 0.0;    ///< of solve_ms: the solve for the safe one-step successors [ms] (0: none)
  double goal_solve_ms = 0.0;  ///< of solve_ms: the goal-reaching solve [ms] (0: none)
  /// From the start of the goal-reaching solve to its last model [ms] (0: no model); the rest of that solve
  /// proved that nothing better exists.
  double last_model_ms = 0.0;
  long models = 0;         ///< models enumerated
  int solves = 0;          ///< clingo solve calls
  long conflicts = 0;      ///< clasp conflicts in those solve calls (how hard the search was)
  long choices = 0;        ///< clasp decisions in those solve calls
  bool cache_hit = false;  ///< the result was reused from an earlier call with the same problem
  /// The goal search stopped as soon as every safe one-step successor had a scenario that no longer one
  /// could improve (always so without preferences and w1 >= 0): the proof that nothing else exists within H was not
  /// needed.
  bool early_stop = false;
  /// Lengths the goal search skipped once every safe one-step successor had been found: those past the
  /// longest at which a class could still improve (with preferences; without them and w1 >= 0 the search stops
  /// instead).
  int lengths_ruled_out = 0;
};

struct ReasoningResult {
  ReasoningStatus status = ReasoningStatus::kUnsat;
  std::vector<Candidate> candidates;
  /// The candidates are goal-free safe one-step successors, not goal-reaching ones: status kFallback, or a
  /// kTimeout that came after the goal search had proven that no scenario reaches the goal within H (then the
  /// list may be incomplete; review 32: such a timeout looked like goal-reaching candidates of length 1). False
  /// for kGoal and kUnsat.
  bool goal_free = false;
  /// Index of the candidate with the highest utility (ties: shorter witness, more progress, then earlier in `candidates`);
  /// -1 if there is none. The evaluation layer may re-rank with consistency.
  int selected = -1;
  ReasoningStats stats;
};

/// Progress of a next snapshot: the sum over the other cars of D(ego, c), higher when the ego is further
/// ahead.
int progress(const htsl::LogicalState& s1);

/// U(a) - U(b) from the weighted differences of U's parts (w1 * dU_effi, w2 * dU_pref, w3 * dU_cons), with 0
/// for a sum within rounding of 0 (8 ulps of the largest part), so that equal utilities tie and go to the
/// tie-break: the rounded sums do not tie (w1 = w2 = 0.1: -0.1 against -0.4 + 0.3; w1 = 0.3, w2 = 0.1:
/// 0.3 * 1 against 0.1 * 3), and the longer witness won on the last bit.
double utility_gain(double effi_part, double pref_part, double cons_part = 0.0);

/// utility_gain of a witness of length n_a with preference utility p_a over one of n_b, p_b.
double utility_difference(int n_a, int p_a, int n_b, int p_b, double w1, double w2);

/// The tie-break between candidates of equal utility: true if `a` goes before `b` (shorter witness, then more
/// progress); false for a full tie.
bool goes_before_in_tie(const Candidate& a, const Candidate& b);

/// The ranking's order, shared by the reasoner's `selected` and the evaluation layer's ranking: true if `a`
/// goes before `b`, by a higher utility (utility_gain of w1 * dU_effi, w2 * dU_pref and `cons_part`, the
/// evaluation's w3 * dU_cons), then goes_before_in_tie; false for a full tie (then the lower index wins).
bool ranks_before(const Candidate& a, const Candidate& b, double w1, double w2, double cons_part = 0.0);

/// The default goal: `F forall c: c != ego -> (exists d: dist(c, ego, d) & d <= 0)` (overtake all).
htsl::FormulaPtr overtake_all_goal();

/// Longest horizon H a reasoning call accepts [steps] (the ground program grows linearly with H).
inline constexpr int kMaxHorizon = 64;
/// Largest time budget [s]; a budget <= 0 means none.
inline constexpr double kMaxTimeBudget = 3600.0;
/// Largest |w1|, |w2|, |w3|, so that utilities stay finite.
inline constexpr double kMaxWeight = 1e6;

/// What validate(ReasoningParams) calls each field in its messages: the keys of `lgl reason`'s JSON by
/// default; the command line names them as its options, an experiment config as its keys.
struct ReasoningParamNames {
  const char* horizon = "horizon";
  const char* time_budget = "time_budget";
  const char* w1 = "weights.w1";
  const char* w2 = "weights.w2";
  const char* w3 = "weights.w3";
};

/// Throws lgl::InputError naming the field (as `names` says) if a parameter is outside its range: horizon
/// 1..kMaxHorizon, time_budget not finite or above kMaxTimeBudget, a weight not finite or above kMaxWeight in
/// size, w3 < 0 (U_cons rewards agreement with the last cycle).
void validate(const ReasoningParams& params, const ReasoningParamNames& names = {});

/// Largest sum of |u| over a problem's preferences (sums must stay far from integer overflow).
inline constexpr long long kMaxUtilityMagnitude = 1'000'000'000;

/// Most distinct sums of the preferences' utilities (the levels U_pref can take): the grounding has a level
/// atom per sum and length, so 12 preferences of utilities 1, 2, 4, .., 2048 took 50 s to ground (and the
/// time budget does not cover grounding). Pf1..Pf5 give 6.
inline constexpr std::size_t kMaxPreferenceLevels = 1000;

/// Most rule instances that the goal and the preferences may ground to over the H + 1 steps, estimated as the
/// product of each rule's variable domains (AspProgram::rule_instances). The estimate bounds the grounder's
/// instantiation; what it costs varies tenfold between formulas (a lane bound through on(c, l) counts all
/// lanes). Pf1..Pf5 and the default goal at H = 12: ~730,000 on the largest snapshot (33 cars, 16 lanes;
/// ~2 s to ground), ~25,000 on 9 cars and 4 lanes. 4 car variables under one quantifier over 33 cars: 4.8e7.
inline constexpr double kMaxRuleInstances = 3'000'000;

/// Throws lgl::InputError if the preferences' |u| add up to more than kMaxUtilityMagnitude or their
/// utilities have more than kMaxPreferenceLevels distinct subset sums.
void validate_preferences(const std::vector<htsl::Preference>& preferences);

/// Throws lgl::InputError naming the problem if the problem is ill-formed: not one state, an invalid
/// scenario, an S0 that breaks the sign-order rule, a goal that is not `F phi`, a formula naming an
/// unknown car, a lane the road lacks or with free variables, a prediction for the ego or an unknown car,
/// preferences beyond validate_preferences.
void validate(const ReasoningProblem& problem);

/// Reusable reasoner. Keeps a watchdog thread, the groundings of the last 16 problem shapes (a new shape
/// costs one grounding, 5-60 ms for ego + 8 cars at H = 12, plus a small H = 1 one for the one-step
/// successors, except with preferences in the solver's order; prepare() can pay it ahead) and, per shape,
/// the results of the last 32 snapshots (timeouts are not kept), so an unchanged snapshot costs only the
/// compilation to text. Results do not depend on earlier calls, except timeouts (whether the budget runs out,
/// and the best so far) and, with fixed_witness_order false and preferences or on shapes whose search order
/// does not fit clasp's levels (AspProgram::fixed_order_complete), which of several equally good witnesses
/// is returned. Not thread-safe (use one per thread).
class Reasoner {
 public:
  explicit Reasoner(ReasoningParams params = {});
  ~Reasoner();
  Reasoner(const Reasoner&) = delete;
  Reasoner& operator=(const Reasoner&) = delete;

  const ReasoningParams& params() const { return params_; }
  /// Throws lgl::InputError (see validate(ReasoningParams)) and keeps the old parameters if `params` is bad.
  void set_params(const ReasoningParams& params) {
    validate(params);
    params_ = params;
  }

  /// Solves one problem. Throws lgl::InputError for an ill-formed problem (see validate()).
  ReasoningResult solve(const ReasoningProblem& problem);

  /// Grounds the program for the problem's shape (cars, lanes, horizon, goal, preferences, predictions)
  /// without solving, so that a later solve() of that shape pays no grounding.
  void prepare(const ReasoningProblem& problem);

  /// The full ASP program (all parts, with #program headers) for the problem, for --print-program.
  std::string program_text(const ReasoningProblem& problem) const;

 private:
  struct Impl;
  ReasoningParams params_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace lgl::reasoning
