// The paper's situations by hand: lane change forced by a blocked lane, RSS rules 1-3, UNSAT, fallback, timeout.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "lgl/evaluation/evaluator.hpp"
#include "lgl/htsl/evaluator.hpp"
#include "lgl/htsl/parser.hpp"
#include "lgl/reasoning/asp_program.hpp"
#include "lgl/reasoning/reasoner.hpp"
#include "lgl/util/error.hpp"
#include "oracle.hpp"
#include "oracle_check.hpp"
#include "test_util.hpp"

namespace {

using lgl::htsl::Action;
using lgl::reasoning::ReasoningStatus;

// A logical snapshot: lanes per car (ego first) and D(car i, car j) for i < j.
lgl::htsl::Scenario snapshot(int lanes, std::vector<std::pair<std::string, int>> cars,
                             std::vector<std::tuple<int, int, int>> dist) {
  lgl::htsl::Scenario sc;
  sc.num_lanes = lanes;
  lgl::htsl::LogicalState s;
  for (auto& [id, lane] : cars) {
    sc.cars.push_back(id);
    s.lane.push_back(lane);
  }
  s.dist.assign(cars.size() * cars.size(), 0);
  for (auto [i, j, d] : dist) s.set_d(i, j, d);
  sc.states.push_back(s);
  return sc;
}

lgl::reasoning::ReasoningResult run(const lgl::htsl::Scenario& sc, const std::string& goal = "", int horizon = 12) {
  lgl::reasoning::ReasoningProblem p;
  p.snapshot = sc;
  if (!goal.empty()) p.goal = lgl::htsl::parse_formula(goal);
  lgl::reasoning::ReasoningParams params;
  params.horizon = horizon;
  params.time_budget = 0.0;
  lgl::reasoning::Reasoner r(params);
  return r.solve(p);
}

// A candidate for the ranking tests: `length`, U_effi = -length, `u_pref` and a witness of that length.
lgl::reasoning::Candidate ranked(int length, int u_pref) {
  lgl::reasoning::Candidate c;
  c.length = length;
  c.u_effi = -length;
  c.u_pref = u_pref;
  c.witness.states.resize(static_cast<std::size_t>(length) + 1);
  c.witness.actions.resize(static_cast<std::size_t>(length));
  return c;
}

bool has_action(const lgl::reasoning::ReasoningResult& r, Action a) {
  return std::any_of(r.candidates.begin(), r.candidates.end(), [&](const auto& c) { return c.action == a; });
}

TEST(PaperCases, BlockedEgoLaneForcesLaneChange) {
  // ego on lane 1 of 3, a car ahead on the same lane: passing it in-lane would need class 1 or 0 (R0, C).
  const auto sc = snapshot(3, {{"ego", 1}, {"f", 1}}, {{0, 1, -2}});
  const auto r = run(sc);
  ASSERT_EQ(r.status, ReasoningStatus::kGoal);
  ASSERT_FALSE(r.candidates.empty());
  for (const auto& c : r.candidates) {
    bool cut = false;
    for (const auto& a : c.witness.actions) cut = cut || a[0] == Action::kCutLeft || a[0] == Action::kCutRight;
    EXPECT_TRUE(cut) << "a witness overtakes without leaving the blocked lane";
    // Shortest possible: cut (1), dec 2->1 (2), dec 1->0 (3).
  }
  const auto best = std::min_element(r.candidates.begin(), r.candidates.end(),
                                     [](const auto& a, const auto& b) { return a.length < b.length; });
  EXPECT_EQ(best->length, 3);
  ASSERT_GE(r.selected, 0);
  EXPECT_EQ(r.candidates[r.selected].length, 3);
}

TEST(PaperCases, CloseCarInLeftLaneForbidsCutLeft) {
  for (int d : {-1, 0, 1}) {
    // car l on lane 0 next to the ego (lane 1): D(l, ego) = d.
    const auto sc = snapshot(3, {{"ego", 1}, {"l", 0}}, {{0, 1, -d}});
    const auto r = run(sc, "F true", 1);  // all safe one-step successors
    ASSERT_EQ(r.status, ReasoningStatus::kGoal);
    EXPECT_FALSE(has_action(r, Action::kCutLeft)) << "D(l, ego) = " << d;
    EXPECT_TRUE(has_action(r, Action::kCutRight)) << "D(l, ego) = " << d;
  }
  const auto far = run(snapshot(3, {{"ego", 1}, {"l", 0}}, {{0, 1, -2}}), "F true", 1);
  EXPECT_TRUE(has_action(far, Action::kCutLeft));
}

TEST(PaperCases, FrontCarWithinRssForbidsDecDist) {
  // ego and f on lane 1, D(f, ego) = 1; r on lane 0 behind the ego (so dec_dist could change D(r, ego)).
  const auto sc = snapshot(2, {{"ego", 1}, {"f", 1}, {"r", 0}}, {{0, 1, -1}, {0, 2, 1}, {1, 2, 2}});
  const auto r = run(sc, "F true", 1);
  EXPECT_FALSE(has_action(r, Action::kDecDist));
  EXPECT_FALSE(has_action(r, Action::kKeep));  // keep leaves class 1 in front (R0)
  EXPECT_TRUE(has_action(r, Action::kIncDist));
  // Control: with f at class 2, dec_dist is possible (it closes in on r's side only: D(r, ego) -1 -> -2).
  const auto far = run(snapshot(2, {{"ego", 1}, {"f", 1}, {"r", 0}}, {{0, 1, -2}, {0, 2, 1}, {1, 2, 2}}), "F true", 1);
  ASSERT_TRUE(has_action(far, Action::kDecDist));
  for (const auto& c : far.candidates)
    if (c.action == Action::kDecDist) {
      EXPECT_EQ(c.next.d(1, 0), 2);
      EXPECT_EQ(c.next.d(2, 0), -2);
    }
}

TEST(PaperCases, UnsatWhenOverlappingOnSingleLane) {
  // One lane, a car overlapping the ego (class 0): keep/inc collide or violate R0, dec breaks R1, no cuts.
  const auto r = run(snapshot(1, {{"ego", 0}, {"f", 0}}, {{0, 1, 0}}));
  EXPECT_EQ(r.status, ReasoningStatus::kUnsat);
  EXPECT_TRUE(r.candidates.empty());
  EXPECT_EQ(r.selected, -1);
}

TEST(PaperCases, FallbackWhenGoalUnreachable) {
  // One lane, a car ahead: it can never be overtaken, but keeping is safe.
  const auto r = run(snapshot(1, {{"ego", 0}, {"f", 0}}, {{0, 1, -2}}), "", 6);
  EXPECT_EQ(r.status, ReasoningStatus::kFallback);
  ASSERT_FALSE(r.candidates.empty());
  EXPECT_TRUE(has_action(r, Action::kKeep));
  EXPECT_FALSE(has_action(r, Action::kIncDist));  // every D(c, ego) is 2: nothing can rise
  EXPECT_FALSE(has_action(r, Action::kDecDist));  // 2 -> 1 in front breaks R0
  for (const auto& c : r.candidates) EXPECT_EQ(c.length, 1);
}

// A prediction's steps past H play no part: they are not compiled (300,000 took 8 s), and a dec_dist past H
// does not make the car's pairs vary; the answer is that of the prediction cut at H.
TEST(PaperCases, PredictionStepsPastTheHorizonAreLeftOut) {
  lgl::reasoning::ReasoningProblem p;
  p.snapshot = snapshot(3, {{"ego", 1}, {"f", 1}}, {{0, 1, -2}});
  p.predictions["f"] = std::vector<Action>(6, Action::kKeep);
  lgl::reasoning::Reasoner r({6, 0.0, 1.0, 1.0, 0.0});
  const auto cut = r.solve(p);
  p.predictions["f"].resize(100000, Action::kDecDist);
  const std::string program = r.program_text(p);
  EXPECT_NE(program.find("pred(1,keep,5)."), std::string::npos);
  EXPECT_EQ(program.find("pred(1,dec_dist,6)."), std::string::npos);
  EXPECT_EQ(program.find("gp(0,1)"), std::string::npos);  // f's pairs stay as if it never moves
  const auto past = lgl::reasoning::Reasoner({6, 0.0, 1.0, 1.0, 0.0}).solve(p);
  ASSERT_EQ(past.status, cut.status);
  ASSERT_EQ(past.candidates.size(), cut.candidates.size());
  for (std::size_t i = 0; i < cut.candidates.size(); ++i) {
    EXPECT_EQ(past.candidates[i].action, cut.candidates[i].action);
    EXPECT_EQ(past.candidates[i].next.dist, cut.candidates[i].next.dist);
    EXPECT_EQ(past.candidates[i].length, cut.candidates[i].length);
  }
}

// A budget spent before the first solve: timeout without running clingo (ReasonerReuse.InterruptedCalls* and
// LateWatchdogInterrupt* stop solves under way).
TEST(PaperCases, TimeoutWithABudgetSpentBeforeSolving) {
  lgl::reasoning::ReasoningProblem p;
  p.snapshot = snapshot(3, {{"ego", 1}, {"f", 1}}, {{0, 1, -2}});
  lgl::reasoning::ReasoningParams params;
  params.time_budget = 1e-7;
  lgl::reasoning::Reasoner r(params);
  const auto res = r.solve(p);
  EXPECT_EQ(res.status, ReasoningStatus::kTimeout);
  EXPECT_EQ(res.stats.solves, 0);
  EXPECT_TRUE(res.candidates.empty());
  // The same reasoner with a budget again solves the whole problem.
  params.time_budget = 0.0;
  r.set_params(params);
  EXPECT_EQ(r.solve(p).status, ReasoningStatus::kGoal);
}

TEST(PaperCases, BadProblemsAreInputErrors) {
  lgl::reasoning::Reasoner r;
  lgl::reasoning::ReasoningProblem p;
  p.snapshot = snapshot(3, {{"ego", 1}, {"f", 1}}, {{0, 1, -2}});
  p.goal = lgl::htsl::parse_formula("G on(ego, 0)");
  EXPECT_THROW(r.solve(p), lgl::InputError);
  p.goal = lgl::htsl::parse_formula("F on(nobody, 0)");
  EXPECT_THROW(r.solve(p), lgl::InputError);
  // occurs is a step's action, not a snapshot's: with it, two goals that agree on every snapshot gave
  // different answers (review 26: 2 against 3 candidates).
  p.goal = lgl::htsl::parse_formula("F (dist(f, ego, 1) <-> (exists a: occurs(f, a) & dist(f, ego, 1)))");
  try {
    r.solve(p);
    ADD_FAILURE() << "a goal with occurs was accepted";
  } catch (const lgl::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no X, F, G, U or occurs"), std::string::npos) << e.what();
  }
  // A lane the road lacks: a typo the answer would hide (a silent fallback, a preference never earned).
  p.goal = lgl::htsl::parse_formula("F on(ego, 7)");
  EXPECT_THROW(r.solve(p), lgl::InputError);
  p.goal = nullptr;
  p.preferences = lgl::htsl::parse_preferences("5 : F left(2, 3)", "test");
  EXPECT_THROW(r.solve(p), lgl::InputError);
  // 12 preferences of utilities 1, 2, .., 2048 have 4096 levels: their grounding took 50 s.
  p.preferences.clear();
  for (int i = 0; i < 12; ++i)
    p.preferences.push_back({1 << i, lgl::htsl::parse_formula("F on(ego, " + std::to_string(i % 3) + ")"), "test"});
  try {
    r.solve(p);
    FAIL() << "no error";
  } catch (const lgl::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("more than 1000 distinct sums"), std::string::npos) << e.what();
  }
  p.preferences.resize(9);  // 512 levels: answered
  EXPECT_EQ(r.solve(p).status, ReasoningStatus::kGoal);
  p.preferences.clear();
  p.goal = nullptr;
  p.predictions["ego"] = {Action::kKeep};
  EXPECT_THROW(r.solve(p), lgl::InputError);
  p.predictions.clear();
  // Inconsistent order: a ahead of b, but a behind the ego and b ahead of it.
  p.snapshot = snapshot(3, {{"ego", 1}, {"a", 0}, {"b", 2}}, {{0, 1, 2}, {0, 2, -2}, {1, 2, 2}});
  EXPECT_THROW(r.solve(p), lgl::InputError);
}

TEST(Evaluation, RanksByUtilityThenLengthThenIndex) {
  const std::vector<lgl::reasoning::Candidate> c{
      ranked(4, 0),  // U = -4
      ranked(3, 0),  // U = -3
      ranked(5, 2),  // U = -3, longer
      ranked(3, 0),  // U = -3, later index
  };
  const lgl::evaluation::EvaluationParams w{1.0, 1.0, 0.0};
  const auto r = lgl::evaluation::rank(c, w);
  ASSERT_EQ(r.size(), 4u);
  EXPECT_EQ(r[0].index, 1u);
  EXPECT_EQ(r[1].index, 3u);
  EXPECT_EQ(r[2].index, 2u);
  EXPECT_EQ(r[3].index, 0u);
  // Consistency: weight 1, candidate 0 gets +2 (best now), candidate 1 is discarded.
  const lgl::evaluation::EvaluationParams w3{1.0, 1.0, 1.0};
  auto cons = [](const lgl::reasoning::Candidate&, std::size_t i) -> std::optional<double> {
    if (i == 1) return std::nullopt;
    return i == 0 ? 2.0 : 0.0;
  };
  const auto r2 = lgl::evaluation::rank(c, w3, cons);
  ASSERT_EQ(r2.size(), 3u);
  EXPECT_EQ(r2[0].index, 0u);
  EXPECT_DOUBLE_EQ(r2[0].utility, -2.0);
  EXPECT_EQ(lgl::evaluation::select_best(c, w3, cons), 0);
  EXPECT_EQ(lgl::evaluation::select_best({}, w), -1);
}

// Equal utility and length: more progress (the sum of D(ego, c) in S1) goes first, whatever the index.
TEST(Evaluation, EqualUtilityAndLengthGoToMoreProgress) {
  std::vector<lgl::reasoning::Candidate> c(2, ranked(2, 0));
  for (auto& k : c) {
    k.next.lane = {0, 0};
    k.next.dist.assign(4, 0);
  }
  c[0].next.set_d(0, 1, -1);  // ego behind the car
  c[1].next.set_d(0, 1, 1);   // ego ahead of it
  const auto r = lgl::evaluation::rank(c, {1.0, 1.0, 0.0});
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(r[0].index, 1u);
  std::swap(c[0], c[1]);
  EXPECT_EQ(lgl::evaluation::rank(c, {1.0, 1.0, 0.0})[0].index, 0u);
}

// With decimal weights, -0.1 * 1 and -0.1 * 4 + 0.1 * 3 are equal but differ in the last bit as sums: the
// tie goes to the shorter witness as documented (the longer one won on rounding), in the evaluation's
// ranking and in the reasoner's selection.
TEST(Evaluation, ATieWithDecimalWeightsGoesToTheShorterWitness) {
  ASSERT_NE(-0.1 * 1 + 0.1 * 0, -0.1 * 4 + 0.1 * 3);  // what the sums of the parts give
  EXPECT_EQ(lgl::reasoning::utility_difference(1, 0, 4, 3, 0.1, 0.1), 0.0);
  EXPECT_GT(lgl::reasoning::utility_difference(1, 1, 4, 3, 0.1, 0.1), 0.0);
  // w1 != w2: 0.3 * 1 and 0.1 * 3 differ in the last bit (the difference of the parts alone did not tie them)
  ASSERT_NE(0.3 * 1, 0.1 * 3);
  EXPECT_EQ(lgl::reasoning::utility_difference(2, 0, 3, 3, 0.3, 0.1), 0.0);
  EXPECT_EQ(lgl::reasoning::utility_difference(3, 3, 2, 0, 0.3, 0.1), 0.0);
  EXPECT_LT(lgl::reasoning::utility_difference(3, 2, 2, 0, 0.3, 0.1), 0.0);
  EXPECT_EQ(lgl::evaluation::select_best({ranked(4, 3), ranked(1, 0)}, {0.1, 0.1, 0.0}), 1);
  EXPECT_EQ(lgl::evaluation::select_best({ranked(3, 3), ranked(2, 0)}, {0.3, 0.1, 0.0}), 1);
}

// The reasoner keeps, per class, the shorter of two equally good witnesses also with w1 != w2: ego alone,
// goal on lane 0 two cuts away; `3 : X X X true` earns 3 for a length of 3 or more, and at w1 = 0.3, w2 = 0.1
// the lengths 2 (U = -0.6) and 3 (U = -0.9 + 0.3) tie. The longer one was kept on the last bit.
TEST(PaperCases, TiedWitnessesWithUnequalWeightsKeepTheShorter) {
  lgl::reasoning::ReasoningProblem p;
  p.snapshot = snapshot(3, {{"ego", 2}}, {});
  p.goal = lgl::htsl::parse_formula("F on(ego, 0)");
  p.preferences = lgl::htsl::parse_preferences("3 : X X X true", "test");
  for (const auto& [w1, w2] : {std::pair{0.3, 0.1}, std::pair{3.0, 1.0}}) {
    SCOPED_TRACE(w1);
    lgl::reasoning::Reasoner r({4, 0.0, w1, w2, 0.0});
    const auto res = r.solve(p);
    ASSERT_EQ(res.status, ReasoningStatus::kGoal);
    bool seen = false;
    for (const auto& c : res.candidates)
      if (c.action == Action::kCutLeft) {
        seen = true;
        EXPECT_EQ(c.length, 2);
        EXPECT_EQ(c.witness.length(), 2u);
        EXPECT_EQ(c.u_pref, 0);
      }
    EXPECT_TRUE(seen);
  }
}

// A consistency value that is not a number would break the ranking's order (a NaN went first): an error.
TEST(Evaluation, ANonFiniteConsistencyIsAnError) {
  std::vector<lgl::reasoning::Candidate> c(2);
  const auto nan_for_0 = [](const lgl::reasoning::Candidate&, std::size_t i) -> std::optional<double> {
    return i == 0 ? std::optional<double>(std::nan("")) : 0.0;
  };
  EXPECT_THROW(lgl::evaluation::rank(c, {1.0, 1.0, 1.0}, nan_for_0), std::invalid_argument);
}

// Witness order, the preferences' part: in the class (dec_dist, S1) two scenarios of 4 steps are equally good,
// one passing the car ahead on the right (earns "F on(ego, rightmost)"), one on the left (earns "F on(ego,
// leftmost)"), none earns both. The witness is the one whose first listed positive preference holds, also
// against the action order (cut_left before cut_right).
TEST(PaperCases, TheWitnessEarnsTheFirstListedPositivePreference) {
  // ego and c on lane 1, c ahead beyond the RSS distance; b on lane 0 just behind (class -1), so that the
  // first dec_dist changes b's class and not c's (R0).
  const auto sc = snapshot(3, {{"ego", 1}, {"c", 1}, {"b", 0}}, {{0, 1, -2}, {0, 2, 1}, {1, 2, 2}});
  for (const bool right_first : {true, false}) {
    const std::string right = "1 : F on(ego, rightmost)\n", left = "1 : F on(ego, leftmost)\n";
    oracle::Problem op;
    op.s0 = sc;
    op.goal_phi = testutil::default_phi();
    op.prefs = lgl::htsl::parse_preferences(right_first ? right + left : left + right, "prefs");
    op.horizon = 6;
    lgl::reasoning::ReasoningParams params;
    params.horizon = op.horizon;
    params.time_budget = 0.0;
    lgl::reasoning::Reasoner r(params);
    const auto res = r.solve(testutil::to_problem(op));
    SCOPED_TRACE(right_first ? "rightmost listed first" : "leftmost listed first");
    testutil::expect_matches_oracle(op, res, 1.0, 1.0);
    const auto dec = std::find_if(res.candidates.begin(), res.candidates.end(),
                                  [](const auto& c) { return c.action == Action::kDecDist; });
    ASSERT_NE(dec, res.candidates.end());
    ASSERT_EQ(dec->length, 4);
    EXPECT_EQ(dec->u_pref, 1);
    EXPECT_EQ(dec->witness.actions.at(1).at(0), right_first ? Action::kCutRight : Action::kCutLeft);
  }
}

// clasp keeps domain-heuristic levels apart only up to 32767 (16 bits; larger ones are clamped). The search
// order numbers its levels densely and leaves the groups that would not fit to clasp, the length staying
// on top: with one level for all, the length was no longer decided first and the early stop returned wrong
// minimal lengths (review 22: 11 cars, a prediction, H = 64 gave length 8 for classes of length 4).
TEST(PaperCases, TheSearchOrderFitsClaspsLevels) {
  const auto goal = lgl::reasoning::overtake_all_goal();
  // Largest shape the inputs allow: 16 lanes, 33 cars, H = 64, every other car predicted to move.
  std::vector<lgl::htsl::Car> cars{{"ego", 7, 0.0, 25.0, 5.0}};
  for (int lane = 0; lane < 16; ++lane) {
    cars.push_back({fmt::format("a{}", lane), lane, 40.0 + lane, 25.0, 5.0});
    cars.push_back({fmt::format("b{}", lane), lane, -10.0 - 0.5 * lane, 25.0, 5.0});
  }
  lgl::reasoning::ReasoningProblem big;
  big.snapshot = lgl::htsl::make_snapshot(lgl::htsl::select_cars(cars, 16), 16, lgl::htsl::RssParams{});
  ASSERT_EQ(big.snapshot.cars.size(), 33u);
  for (std::size_t i = 1; i < big.snapshot.cars.size(); ++i) big.predictions[big.snapshot.cars[i]] = {Action::kIncDist};
  const auto full = lgl::reasoning::compile_program(big, *goal, lgl::reasoning::kMaxHorizon);
  EXPECT_LE(full.top_level, lgl::reasoning::kMaxHeuristicLevel);
  EXPECT_FALSE(full.fixed_order_complete);  // 528 predicted pairs x 64 steps do not fit
  // A shape of the benchmark's size fits whole.
  lgl::reasoning::ReasoningProblem small = big;
  small.predictions.clear();
  small.predictions[big.snapshot.cars[1]] = {Action::kIncDist};
  const auto twelve = lgl::reasoning::compile_program(small, *goal, 12);
  EXPECT_TRUE(twelve.fixed_order_complete);
  EXPECT_LE(twelve.top_level, lgl::reasoning::kMaxHeuristicLevel);
}

// The reviewer's case: a prediction at the last step only makes H = 64 a shape with predicted pairs; the
// scenarios that matter are 4-5 steps long, so H = 12 and H = 64 must give the same answer.
TEST(PaperCases, ALongHorizonWithPredictionsGivesTheShortHorizonsLengths) {
  const std::vector<lgl::htsl::Car> cars{
      {"ego", 2, 0.0, 25.0, 5.0},       {"a0", 0, 20.45, 28.17, 5.0},  {"b0", 0, -23.28, 21.06, 5.0},
      {"a1", 1, 61.98, 23.39, 5.0},     {"b1", 1, -21.03, 27.46, 5.0}, {"a2", 2, 29.39, 18.34, 5.0},
      {"b2", 2, -24.72, 23.19, 5.0},    {"a3", 3, 92.66, 18.03, 5.0},  {"b3", 3, -16.91, 26.66, 5.0},
      {"a4", 4, 31.31, 29.34, 5.0},     {"b4", 4, -26.03, 18.37, 5.0}};
  lgl::reasoning::ReasoningProblem p;
  p.snapshot = lgl::htsl::make_snapshot(lgl::htsl::select_cars(cars, 5), 5, lgl::htsl::RssParams{});
  ASSERT_EQ(p.snapshot.cars.size(), 11u);
  p.goal = lgl::htsl::parse_formula("F on(ego, 0)");
  p.predictions["a0"] = std::vector<Action>(63, Action::kKeep);
  p.predictions["a0"].push_back(Action::kIncDist);
  lgl::reasoning::ReasoningParams params;
  params.time_budget = 0.0;
  params.horizon = 12;
  const auto short_h = lgl::reasoning::Reasoner(params).solve(p);
  params.horizon = lgl::reasoning::kMaxHorizon;
  const auto long_h = lgl::reasoning::Reasoner(params).solve(p);
  ASSERT_EQ(short_h.status, ReasoningStatus::kGoal);
  ASSERT_EQ(long_h.status, ReasoningStatus::kGoal);
  ASSERT_EQ(long_h.candidates.size(), short_h.candidates.size());
  for (std::size_t i = 0; i < short_h.candidates.size(); ++i) {
    EXPECT_EQ(long_h.candidates[i].next, short_h.candidates[i].next) << i;
    EXPECT_EQ(long_h.candidates[i].length, short_h.candidates[i].length) << i;
    EXPECT_EQ(long_h.candidates[i].utility, short_h.candidates[i].utility) << i;
  }
}

}  // namespace

// Finite-trace ends (LTLf): X is false at the last step, so `G X true` never holds and `F !X true` always
// does (at the last step). Each earns its utility through the witness of every candidate or of none.
TEST(PaperCases, NextIsFalseAtTheLastStep) {
  const auto sc = snapshot(3, {{"ego", 1}, {"f", 1}}, {{0, 1, -2}});
  for (const auto& [text, earned] : std::vector<std::pair<std::string, int>>{
           {"1 : G X true", 0}, {"1 : F !(X true)", 1}, {"1 : F (X !on(ego, 1))", 1}, {"1 : G !(X occurs(ego, keep))", 1}}) {
    SCOPED_TRACE(text);
    lgl::reasoning::ReasoningProblem p;
    p.snapshot = sc;
    p.preferences = lgl::htsl::parse_preferences(text, "test");
    lgl::reasoning::Reasoner r({12, 0.0, 1.0, 1.0, 0.0});
    const auto res = r.solve(p);
    ASSERT_EQ(res.status, ReasoningStatus::kGoal);
    ASSERT_FALSE(res.candidates.empty());
    for (const auto& c : res.candidates) {
      EXPECT_EQ(c.u_pref, earned);
      EXPECT_EQ(lgl::htsl::preference_utility(p.preferences, c.witness), earned);
    }
  }
}

// The stats split solve_ms into its solve calls: the one-step successors, the goal search and, within it, the
// time to its last model.
TEST(PaperCases, StatsSplitTheSolveTime) {
  const auto sc = snapshot(3, {{"ego", 1}, {"f", 1}}, {{0, 1, -2}});
  const auto r = run(sc);
  ASSERT_EQ(r.status, ReasoningStatus::kGoal);
  EXPECT_EQ(r.stats.solves, 2);
  EXPECT_GT(r.stats.one_step_ms, 0.0);
  EXPECT_GT(r.stats.goal_solve_ms, 0.0);
  EXPECT_NEAR(r.stats.one_step_ms + r.stats.goal_solve_ms, r.stats.solve_ms, 1e-9);
  EXPECT_GT(r.stats.last_model_ms, 0.0);
  EXPECT_LE(r.stats.last_model_ms, r.stats.goal_solve_ms);
  // With a preference, too, in the fixed order (the default); in the solver's order the one-step successors
  // are only solved for when no goal is reachable.
  lgl::reasoning::ReasoningProblem p;
  p.snapshot = sc;
  p.preferences = lgl::htsl::parse_preferences("1 : F on(ego, 0)", "test");
  lgl::reasoning::ReasoningParams params;
  params.time_budget = 0.0;
  const auto fixed = lgl::reasoning::Reasoner(params).solve(p);
  ASSERT_EQ(fixed.status, ReasoningStatus::kGoal);
  EXPECT_EQ(fixed.stats.solves, 2);
  EXPECT_GT(fixed.stats.one_step_ms, 0.0);
  EXPECT_NEAR(fixed.stats.one_step_ms + fixed.stats.goal_solve_ms, fixed.stats.solve_ms, 1e-9);
  params.fixed_witness_order = false;
  lgl::reasoning::Reasoner reasoner(params);
  const auto pr = reasoner.solve(p);
  ASSERT_EQ(pr.status, ReasoningStatus::kGoal);
  EXPECT_EQ(pr.stats.solves, 1);
  EXPECT_EQ(pr.stats.one_step_ms, 0.0);
  EXPECT_NEAR(pr.stats.goal_solve_ms, pr.stats.solve_ms, 1e-9);
  // A cached answer solves nothing.
  const auto again = reasoner.solve(p);
  EXPECT_TRUE(again.stats.cache_hit);
  EXPECT_EQ(again.stats.goal_solve_ms + again.stats.one_step_ms + again.stats.last_model_ms, 0.0);
  // No goal within H: the goal search finds no model, the one-step solve gives the fallback.
  const auto fb = run(snapshot(1, {{"ego", 0}, {"f", 0}}, {{0, 1, -2}}), "", 6);
  ASSERT_EQ(fb.status, ReasoningStatus::kFallback);
  EXPECT_EQ(fb.stats.last_model_ms, 0.0);
  EXPECT_GT(fb.stats.one_step_ms, 0.0);
}

TEST(ReasoningInput, ParametersAndUtilitiesOutsideTheirRangeAreInputErrors) {
  // each of these used to give a wrong answer with exit 0 (a budget past the clock's range timed out at once,
  // utilities wrapped around) or to hang (a huge horizon)
  lgl::reasoning::ReasoningProblem p;
  p.snapshot = snapshot(2, {{"ego", 0}}, {});
  auto error_of = [&](const lgl::reasoning::ReasoningParams& params) -> std::string {
    try {
      lgl::reasoning::Reasoner(params).solve(p);
    } catch (const lgl::InputError& e) {
      return e.what();
    }
    return "";
  };
  lgl::reasoning::ReasoningParams ok;
  EXPECT_EQ(error_of(ok), "");
  auto with = [&](auto edit) {
    lgl::reasoning::ReasoningParams q;
    edit(q);
    return error_of(q);
  };
  EXPECT_NE(with([](auto& q) { q.horizon = 65; }).find("horizon: must be in 1..64"), std::string::npos);
  EXPECT_NE(with([](auto& q) { q.time_budget = 1e12; }).find("time_budget"), std::string::npos);
  EXPECT_NE(with([](auto& q) { q.time_budget = std::nan(""); }).find("time_budget"), std::string::npos);
  EXPECT_NE(with([](auto& q) { q.w2 = 1e308; }).find("weights.w2"), std::string::npos);
  EXPECT_NE(with([](auto& q) { q.w3 = -1; }).find("weights.w3"), std::string::npos);
  for (int i = 0; i < 1001; ++i) p.preferences.push_back(lgl::htsl::parse_preferences("1000000 : true", "t").at(0));
  EXPECT_NE(error_of(ok).find("preferences: the utilities' magnitudes add up to 1001000000"), std::string::npos);
}

// Review 32 (D1): each car variable multiplies a rule's instances by the number of cars, and the time budget does
// not cover grounding: 4 car variables under one quantifier over 33 cars took 86 s and 2.75 GB. Review 33: the cap
// counts every formula and every step (15 formulas each under a per-formula cap took 42 s at H = 64). Such a
// problem is refused, naming the largest formula, before anything is grounded; the largest snapshot (33 cars on
// 16 lanes) with the paper's five preferences and the default goal is not.
lgl::htsl::Scenario spread_snapshot(int cars_count, int lanes) {
  std::vector<lgl::htsl::Car> cars{{"ego", 0, 0.0, 25.0, 5.0}};
  for (int i = 1; i < cars_count; ++i) cars.push_back({fmt::format("c{}", i), i % lanes, 12.0 * i - 200.0, 25.0, 5.0});
  return lgl::htsl::make_snapshot(cars, lanes, lgl::htsl::RssParams{});
}

TEST(ReasoningInput, AProblemTooLargeToGroundIsRefusedButThePapersIsNot) {
  lgl::reasoning::ReasoningProblem p;
  p.snapshot = spread_snapshot(33, 16);
  for (int k = 1; k <= 5; ++k)
    for (auto& pref : testutil::paper_preference(k)) p.preferences.push_back(pref);
  const auto goal = lgl::reasoning::overtake_all_goal();
  const double papers = lgl::reasoning::compile_program(p, *goal, 12).rule_instances;
  EXPECT_GT(papers, 1e5);
  EXPECT_LT(papers, lgl::reasoning::kMaxRuleInstances / 3);
  // The estimate counts every step: H + 1 of them.
  EXPECT_DOUBLE_EQ(lgl::reasoning::compile_program(p, *goal, 25).rule_instances, papers * 26 / 13);

  // 4 car variables: the estimate grows with cars^4 (doubling the cars gives about 16 times as much).
  p.preferences = lgl::htsl::parse_preferences(
      "1 : exists v0, v1, v2, v3: on(v0, 0) & on(v1, 0) & on(v2, 0) & on(v3, 0) & (v0 != v1 | v1 != v2 | v2 != v3)",
      "blow.pref");
  p.snapshot = spread_snapshot(10, 4);
  const double ten = lgl::reasoning::compile_program(p, *goal, 1).rule_instances;
  p.snapshot = spread_snapshot(20, 4);
  const double twenty = lgl::reasoning::compile_program(p, *goal, 1).rule_instances;
  EXPECT_GT(twenty / ten, 14.0);
  EXPECT_LT(twenty / ten, 16.5);
  // The cap: the longest horizon under it is accepted, one step more is refused, naming the formula.
  const int longest = static_cast<int>(lgl::reasoning::kMaxRuleInstances / (twenty / 2)) - 1;
  ASSERT_GE(longest, 1);
  ASSERT_LT(longest, lgl::reasoning::kMaxHorizon);
  EXPECT_NO_THROW((void)lgl::reasoning::compile_program(p, *goal, longest));
  try {
    (void)lgl::reasoning::compile_program(p, *goal, longest + 1);
    ADD_FAILURE() << "over the cap";
  } catch (const lgl::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("blow.pref:1: too large to ground"), std::string::npos) << e.what();
  }
  // and a Reasoner refuses it before grounding, as `lgl reason` does
  p.snapshot = spread_snapshot(33, 16);
  lgl::reasoning::Reasoner r;
  EXPECT_THROW((void)r.solve(p), lgl::InputError);
}

// Review 32 (D2): with preferences in the solver's order the goal search comes first (in the fixed order it did
// then too); when it proved that no scenario reaches the goal and the budget then cut the one-step search, the
// answer was "timeout" with goal-free one-step successors that looked like goal-reaching candidates of length 1.
// `goal_free` now says which they are. The budgets sweep over the time the two solves take (where the cut falls
// depends on the machine), and every answer must say the truth: nothing here reaches the goal (`F false`).
TEST(PaperCases, GoalFreeCandidatesAreMarkedAsSuchEvenWhenTheBudgetCutsThem) {
  std::vector<lgl::htsl::Car> cars{{"ego", 1, 0.0, 25.0, 5.0}};
  for (int i = 0; i < 8; ++i) cars.push_back({fmt::format("c{}", i), i % 4, -25.0 + 13.0 * i, 22.0 + i, 5.0});
  lgl::reasoning::ReasoningProblem p;
  p.snapshot = lgl::htsl::make_snapshot(cars, 4, lgl::htsl::RssParams{});
  ASSERT_EQ(p.snapshot.cars.size(), 9u);
  p.goal = lgl::htsl::parse_formula("F false");
  for (int k = 1; k <= 5; ++k)
    for (auto& pref : testutil::paper_preference(k)) p.preferences.push_back(pref);
  lgl::reasoning::ReasoningParams params;
  params.time_budget = 0.0;
  params.fixed_witness_order = false;  // the order in which the goal search comes first
  lgl::reasoning::Reasoner full_reasoner(params);
  const auto full = full_reasoner.solve(p);
  ASSERT_EQ(full.status, ReasoningStatus::kFallback);
  EXPECT_TRUE(full.goal_free);
  ASSERT_GT(full.candidates.size(), 1u);
  // Budgets inside the window where the cut falls: after the goal search (which ends at once: `false` never
  // holds), within the one-step search. The window comes from the full answer's own timings, so that a faster or
  // slower machine lands in it too (review 33: fixed budgets might never hit it).
  const double goal_s = full.stats.goal_solve_ms / 1000.0, one_step_s = full.stats.one_step_ms / 1000.0;
  // The answer of a fresh Reasoner (no cached answer) with the shape grounded and `budget` [s].
  const auto answer_within = [&](double budget) {
    params.time_budget = budget;
    lgl::reasoning::Reasoner r(params);
    r.prepare(p);
    return r.solve(p);
  };
  int goal_free_timeouts = 0;
  for (int i = 0; i < 200 && goal_free_timeouts < 3; ++i) {
    // spread over the window and a little past both ends, against timing noise between the calls
    const auto res = answer_within(goal_s * (1.0 + 0.5 * (i % 3)) + one_step_s * (0.02 + 1.1 * ((i * 7) % 20) / 19.0));
    ASSERT_TRUE(res.status == ReasoningStatus::kTimeout || res.status == ReasoningStatus::kFallback) << i;
    if (!res.candidates.empty()) EXPECT_TRUE(res.goal_free) << "budget " << params.time_budget << " s";
    for (const auto& c : res.candidates) EXPECT_EQ(c.length, 1);
    if (res.status == ReasoningStatus::kFallback) EXPECT_EQ(res.candidates.size(), full.candidates.size());
    goal_free_timeouts += res.status == ReasoningStatus::kTimeout && res.goal_free && !res.candidates.empty();
  }
  RecordProperty("goal_free_timeouts", goal_free_timeouts);
  EXPECT_GE(goal_free_timeouts, 1);  // the case under test occurred
  // In the fixed order the one-step successors come first (review 34, T4): a cut there leaves no candidate, and the
  // goal search after them ends at once, so an answer is either the whole fallback or a timeout with nothing.
  params.fixed_witness_order = true;
  params.time_budget = 0.0;
  const double fixed_one_step_s = lgl::reasoning::Reasoner(params).solve(p).stats.one_step_ms / 1000.0;
  int empty_timeouts = 0;
  for (int i = 0; i < 60; ++i) {
    const auto res = answer_within(fixed_one_step_s * (0.02 + 1.5 * (i % 20) / 19.0));
    ASSERT_TRUE(res.status == ReasoningStatus::kTimeout || res.status == ReasoningStatus::kFallback) << i;
    if (res.status == ReasoningStatus::kTimeout) {
      EXPECT_TRUE(res.candidates.empty()) << "budget " << params.time_budget << " s";
      EXPECT_FALSE(res.goal_free);
      ++empty_timeouts;
    } else {
      EXPECT_TRUE(res.goal_free);
      EXPECT_EQ(res.candidates.size(), full.candidates.size());
    }
  }
  EXPECT_GE(empty_timeouts, 1);  // the cut occurred
  // and a goal-reaching answer is not goal-free
  p.goal = nullptr;
  params.time_budget = 0.0;
  EXPECT_FALSE(lgl::reasoning::Reasoner(params).solve(p).goal_free);
}

// The "no keep after step 0" rule with preferences (kNoKeepAfterStepZero) needs each of its guards; each case
// below is answered wrongly without one of them (review 34, T2 and T3), checked against the oracle for w1 = 0, 1, 2.
// - No predictions: the ego must wait (keep) beside a car that is predicted to cut away; the keep repeats no
//   snapshot then.
// - No X: a preference that wants two snapshots in a row at class -1, which only a keep after step 0 gives.
// - No occurs: a preference on the keep itself, rewarded with w2 < 0.
TEST(PaperCases, TheNoKeepRuleHoldsOnlyForStutterInvariantPreferencesWithoutPredictions) {
  struct Case {
    const char* what;
    int lanes;
    std::vector<int> lanes_of;  // ego, b
    const char* goal;
    const char* preference;
    std::vector<Action> b_prediction;
    int horizon;
    double w2;
  };
  const std::vector<Case> cases{
      {"prediction", 3, {2, 1}, "on(ego, 1)", "1 : G (exists c: c != ego & dist(c, ego, 0))", {Action::kKeep, Action::kCutLeft}, 3, 1.0},
      {"X", 2, {1, 0}, "dist(b, ego, -2)", "3 : F (dist(b, ego, -1) & X dist(b, ego, -1))", {}, 4, 1.0},
      {"occurs", 2, {1, 0}, "dist(b, ego, -2)", "-2 : F occurs(ego, keep)", {}, 4, -1.0},
  };
  for (const Case& k : cases) {
    oracle::Problem p;
    p.s0.num_lanes = k.lanes;
    p.s0.cars = {"ego", "b"};
    lgl::htsl::LogicalState s;
    s.lane = k.lanes_of;
    s.dist.assign(4, 0);
    p.s0.states.push_back(s);
    p.goal_phi = lgl::htsl::parse_formula(k.goal, "goal");
    p.prefs = lgl::htsl::parse_preferences(k.preference, "pref");
    if (!k.b_prediction.empty()) p.pred["b"] = k.b_prediction;
    p.horizon = k.horizon;
    bool keep_after_step_zero_wins = false;  // the case needs what the rule would forbid
    for (double w1 : {1.0, 0.0, 2.0}) {
      SCOPED_TRACE(::testing::Message() << k.what << ", w1 " << w1);
      lgl::reasoning::ReasoningParams params;
      params.horizon = k.horizon;
      params.time_budget = 0.0;
      params.w1 = w1;
      params.w2 = k.w2;
      const auto res = lgl::reasoning::Reasoner(params).solve(testutil::to_problem(p));
      ASSERT_EQ(res.status, ReasoningStatus::kGoal);
      testutil::expect_matches_oracle(p, res, params.w1, params.w2);
      for (const auto& c : res.candidates)
        for (std::size_t t = 1; t < c.witness.actions.size(); ++t)
          keep_after_step_zero_wins = keep_after_step_zero_wins || c.witness.actions[t][0] == Action::kKeep;
    }
    EXPECT_TRUE(keep_after_step_zero_wins) << k.what << ": no witness keeps after step 0, so the case tests nothing";
  }
}

// compile_program refuses a preference without a formula (it reads the formulas for the keep rule first).
TEST(PaperCases, APreferenceWithoutAFormulaIsAnInputErrorInCompileProgram) {
  lgl::reasoning::ReasoningProblem p;
  p.snapshot = snapshot(2, {{"ego", 0}}, {});
  p.preferences.push_back(lgl::htsl::Preference{1, nullptr, "null"});
  for (bool fixed : {true, false})
    EXPECT_THROW((void)lgl::reasoning::compile_program(p, *lgl::reasoning::overtake_all_goal(), 3, fixed), lgl::InputError);
}

// Review 32 (N3): w1 = 0 and w2 * U_pref = -0.0 gave a utility of -0.0, written "-0.0" in the JSON answer.
TEST(PaperCases, AZeroUtilityIsPositiveZero) {
  lgl::reasoning::ReasoningProblem p;
  p.snapshot = snapshot(3, {{"ego", 1}, {"f", 1}}, {{0, 1, -2}});
  for (const auto& [w1, w2] : {std::pair{0.0, -1.0}, std::pair{0.0, 0.0}}) {
    const auto res = lgl::reasoning::Reasoner({6, 0.0, w1, w2, 0.0}).solve(p);
    ASSERT_FALSE(res.candidates.empty());
    for (const auto& c : res.candidates) {
      EXPECT_EQ(c.utility, 0.0);
      EXPECT_FALSE(std::signbit(c.utility)) << w1 << " " << w2;
    }
  }
}
