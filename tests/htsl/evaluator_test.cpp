#include <gtest/gtest.h>

#include <fstream>
#include <random>
#include <sstream>

#include "lgl/htsl/evaluator.hpp"
#include "lgl/htsl/parser.hpp"
#include "lgl/htsl/printer.hpp"
#include "lgl/util/error.hpp"
#include "random_formula.hpp"

using namespace lgl::htsl;
using lgl::htsl::test_util::FormulaGenerator;

namespace {

std::string data(const std::string& rel) {
  std::ifstream in(std::string(LGL_DATA_DIR) + "/" + rel);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

FormulaPtr pref(int k) {
  const std::string name = "preferences/pf" + std::to_string(k) + ".pref";
  return parse_preferences(data(name), name).at(0).formula;
}

// A scenario built step by step: lanes per car and D(c, ego) of the other cars (all others keep).
struct Builder {
  Scenario sc;
  Builder(int lanes, std::vector<std::string> cars) {
    sc.num_lanes = lanes;
    sc.cars = std::move(cars);
  }
  // lanes[i] for car i; d_to_ego[i] = D(car i, ego) (index 0 ignored); other pairs from `others`.
  Builder& state(std::vector<int> lanes, std::vector<int> d_to_ego,
                 std::vector<std::tuple<int, int, int>> others = {}) {
    LogicalState s;
    const std::size_t n = sc.cars.size();
    s.lane = std::move(lanes);
    s.dist.assign(n * n, 0);
    for (std::size_t i = 1; i < n; ++i) s.set_d(i, 0, d_to_ego[i]);
    for (auto [i, j, d] : others) s.set_d(i, j, d);
    sc.states.push_back(s);
    return *this;
  }
  Builder& ego(Action a) {
    std::vector<Action> step(sc.cars.size(), Action::kKeep);
    step[0] = a;
    sc.actions.push_back(step);
    return *this;
  }
};

bool eval(const char* text, const Scenario& sc, std::size_t step = 0) { return holds(*parse_formula(text), sc, step); }

// Ego behind c on lane 1 of 3, then moves next to c and draws level with it.
Scenario overtake(Action cut, int ego_lane_after) {
  Builder b(3, {"ego", "c"});
  b.state({1, 1}, {0, 2}).ego(cut);
  b.state({ego_lane_after, 1}, {0, 2}).ego(Action::kDecDist);
  b.state({ego_lane_after, 1}, {0, 1}).ego(Action::kDecDist);
  b.state({ego_lane_after, 1}, {0, 0});
  return b.sc;
}

}  // namespace

TEST(Evaluator, Pf1HoldsWhenOvertakingFromTheRight) {
  const Scenario sc = overtake(Action::kCutRight, 2);  // ego on lane 2, right of c's lane 1
  EXPECT_TRUE(holds(*pref(1), sc));
  EXPECT_FALSE(holds(*pref(2), sc));
  // Only from the start: at step 1 c is no longer on the ego's lane.
  EXPECT_FALSE(holds(*pref(1), sc, 1));
}

TEST(Evaluator, Pf1FailsWhenOvertakingFromTheLeft) {
  const Scenario sc = overtake(Action::kCutLeft, 0);
  EXPECT_FALSE(holds(*pref(1), sc));
  EXPECT_TRUE(holds(*pref(2), sc));
}

TEST(Evaluator, Pf1NeedsToDrawLevel) {
  Scenario sc = overtake(Action::kCutRight, 2);
  sc.states.back().set_d(1, 0, 1);  // c still ahead at the end
  EXPECT_FALSE(holds(*pref(1), sc));
}

TEST(Evaluator, GoalReachedOnlyAtTheEnd) {
  const FormulaPtr goal = parse_formula(data("goals/overtake_all.htsl"));
  const Scenario sc = overtake(Action::kCutRight, 2);
  EXPECT_TRUE(holds(*goal, sc));
  const FormulaPtr phi = goal->children[0];
  EXPECT_FALSE(holds(*phi, sc, 0));
  EXPECT_FALSE(holds(*phi, sc, 2));
  EXPECT_TRUE(holds(*phi, sc, 3));
}

TEST(Evaluator, LaneAndSandwichPreferences) {
  const Scenario right = overtake(Action::kCutRight, 2);
  EXPECT_TRUE(holds(*pref(3), right));   // ends on lane 2 = rightmost of 3
  EXPECT_FALSE(holds(*pref(4), right));
  const Scenario left = overtake(Action::kCutLeft, 0);
  EXPECT_FALSE(holds(*pref(3), left));
  EXPECT_TRUE(holds(*pref(4), left));

  // Sandwiched at step 1: c1 ahead (class 2) and c2 behind within RSS (class -1), all on lane 1.
  Builder b(3, {"ego", "c1", "c2"});
  b.state({1, 1, 1}, {0, 2, -2}, {{1, 2, 2}}).ego(Action::kIncDist);
  b.state({1, 1, 1}, {0, 2, -1}, {{1, 2, 2}});
  EXPECT_TRUE(holds(*pref(5), b.sc));
  Scenario free = b.sc;
  free.states[1].set_d(2, 0, -2);
  EXPECT_FALSE(holds(*pref(5), free));
  Scenario other_lane = b.sc;
  other_lane.states[1].lane[2] = 2;
  EXPECT_FALSE(holds(*pref(5), other_lane));
}

TEST(Evaluator, PreferenceUtilitySumsHoldingPreferences) {
  const Scenario sc = overtake(Action::kCutRight, 2);
  std::vector<Preference> prefs = {{-1, pref(1), "a"}, {5, pref(3), "b"}, {7, pref(4), "c"}, {-3, pref(2), "d"}};
  EXPECT_EQ(preference_utility(prefs, sc), 4);  // Pf1 (-1) and Pf3 (+5) hold, Pf4 and Pf2 do not
  EXPECT_EQ(preference_utility({}, sc), 0);
}

TEST(Evaluator, TemporalOperatorsAtTheLastStep) {
  const Scenario sc = overtake(Action::kCutRight, 2);  // n = 3
  EXPECT_FALSE(eval("X true", sc, 3));
  EXPECT_TRUE(eval("!X true", sc, 3));
  EXPECT_TRUE(eval("X true", sc, 2));
  EXPECT_TRUE(eval("X X X true", sc, 0));
  EXPECT_FALSE(eval("X X X X true", sc, 0));
  EXPECT_TRUE(eval("F dist(c, ego, 0)", sc, 3));
  EXPECT_TRUE(eval("G dist(c, ego, 0)", sc, 3));
  EXPECT_FALSE(eval("G dist(c, ego, 0)", sc, 2));
  EXPECT_FALSE(eval("F on(ego, 1)", sc, 1));    // left lane 1 after step 0
  EXPECT_TRUE(eval("F on(ego, 1)", sc, 0));
  EXPECT_TRUE(eval("G on(ego, 2)", sc, 1));
  EXPECT_TRUE(eval("on(ego, 1) U on(ego, 2)", sc, 0));
  EXPECT_TRUE(eval("false U dist(c, ego, 0)", sc, 3));
  EXPECT_FALSE(eval("true U false", sc, 0));        // strong until: phi2 must happen
  EXPECT_FALSE(eval("dist(c, ego, 2) U dist(c, ego, 0)", sc, 0));  // class 1 at step 2 breaks it
  EXPECT_TRUE(eval("(exists d: dist(c, ego, d) & d >= 1) U dist(c, ego, 0)", sc, 0));
  EXPECT_THROW(eval("true", sc, 4), lgl::InputError);
}

TEST(Evaluator, OccursFollowsActionsAndIsFalseAtTheLastStep) {
  const Scenario sc = overtake(Action::kCutRight, 2);
  EXPECT_TRUE(eval("occurs(ego, cut_right)", sc, 0));
  EXPECT_TRUE(eval("occurs(c, keep)", sc, 0));
  EXPECT_TRUE(eval("X occurs(ego, dec_dist)", sc, 0));
  EXPECT_FALSE(eval("occurs(ego, keep)", sc, 3));
  EXPECT_FALSE(eval("exists a: occurs(ego, a)", sc, 3));
  EXPECT_TRUE(eval("exists a: occurs(ego, a)", sc, 2));
  EXPECT_TRUE(eval("forall a: occurs(c, a) -> a = keep", sc, 0));
  EXPECT_TRUE(eval("G (X true -> exists a: occurs(ego, a) & a != keep)", sc, 0));
}

TEST(Evaluator, QuantifiersOverCarsLanesDistances) {
  const Scenario sc = overtake(Action::kCutRight, 2);
  EXPECT_TRUE(eval("forall c: exists l: on(c, l)", sc));
  EXPECT_TRUE(eval("exists x: x != ego & on(x, 1)", sc));
  EXPECT_FALSE(eval("exists x: on(x, 2)", sc, 0));
  EXPECT_TRUE(eval("exists x: on(x, 2)", sc, 1));
  EXPECT_TRUE(eval("exists l: forall x: !on(x, l)", sc));    // lane 0 (and 2) empty at step 0
  EXPECT_TRUE(eval("forall l: l = leftmost | exists l2: left(l2, l)", sc));
  EXPECT_TRUE(eval("exists l: left(l, rightmost) & l = 1", sc));
  EXPECT_FALSE(eval("exists l: (on(ego, l) | true) & l = 3", sc));  // lanes range over 0..2 only
  EXPECT_TRUE(eval("exists l: (on(ego, l) | true) & l = 2", sc));
  EXPECT_TRUE(eval("forall d: dist(ego, ego, d) -> d = 0", sc));
  EXPECT_TRUE(eval("forall x, y: exists d: dist(x, y, d)", sc));
  EXPECT_TRUE(eval("forall x, y, d: dist(x, y, d) -> dist(y, x, 0) | !dist(x, y, 0)", sc));
  EXPECT_FALSE(eval("left(2, 3)", sc));   // lane 3 does not exist on a 3-lane road
  EXPECT_TRUE(eval("left(1, 2) & !left(2, 1) & !left(1, 1)", sc));

  // A one-lane road has no lane left of the rightmost.
  Builder one(1, {"ego"});
  one.state({0}, {0});
  EXPECT_FALSE(eval("exists l: left(l, rightmost)", one.sc));
  EXPECT_TRUE(eval("forall l: l = leftmost & l = rightmost", one.sc));
  // Counting lanes through quantifiers: three lanes in a row exist, four do not.
  EXPECT_TRUE(eval("exists l1, l2, l3: left(l1, l2) & left(l2, l3)", sc));
  EXPECT_FALSE(eval("exists l1, l2, l3, l4: left(l1, l2) & left(l2, l3) & left(l3, l4)", sc));
}

TEST(Evaluator, UnknownCarConstantIsAnInputErrorNamingIt) {
  const Scenario sc = overtake(Action::kCutRight, 2);
  try {
    eval("false & on(c9, 1)", sc);  // even where short-circuiting would skip it
    FAIL();
  } catch (const lgl::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'c9'"), std::string::npos) << e.what();
  }
}

// Every binding is enumerated before the body is evaluated: 16 lanes and k lane variables are 16^k bodies
// (k = 9 took hours). Past kMaxQuantifierAssignments it is an error, below it an answer.
TEST(Evaluator, TooManyQuantifierBindingsIsAnInputError) {
  Builder b(16, {"ego", "c"});
  b.state({1, 1}, {0, 2});
  // 16^5 = 1 million bindings: answered (false: the body contains false)
  EXPECT_FALSE(eval("exists l1, l2, l3, l4, l5: on(ego, l1) & on(ego, l2) & on(ego, l3) & on(ego, l4) & "
                    "on(ego, l5) & false",
                    b.sc));
  try {  // 16^6 = 16.8 million
    eval("exists l1, l2, l3, l4, l5, l6: on(ego, l1) & on(ego, l2) & on(ego, l3) & on(ego, l4) & on(ego, l5) & "
         "on(ego, l6) & false",
         b.sc);
    FAIL() << "no error";
  } catch (const lgl::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("more than 5000000 variable assignments"), std::string::npos) << e.what();
  }
}

// F, G and U keep their value per step: evaluated afresh, k nested operators over n steps cost C(k + n, n)
// evaluations of the innermost (30 F over 12 steps: ~1e10, the command never returned).
TEST(Evaluator, NestedTemporalOperatorsAreAnsweredWithoutBlowUp) {
  Builder b(3, {"ego", "c"});
  for (int i = 0; i < 12; ++i) b.state({1, 1}, {0, 2}).ego(Action::kKeep);
  b.state({2, 1}, {0, 2});
  std::string f, g, u;
  for (int k = 0; k < 40; ++k) {
    f += "F ";
    g += "G ";
    u += "on(ego, 1) U ";
  }
  EXPECT_TRUE(eval((f + "on(ego, 2)").c_str(), b.sc));
  EXPECT_FALSE(eval((f + "false").c_str(), b.sc));
  EXPECT_FALSE(eval((g + "on(ego, 1)").c_str(), b.sc));
  EXPECT_TRUE(eval((g + "F on(ego, 2)").c_str(), b.sc));
  EXPECT_TRUE(eval((u + "on(ego, 2)").c_str(), b.sc));
  EXPECT_FALSE(eval((u + "on(ego, 0)").c_str(), b.sc));
  // inside a quantifier the values are kept per binding: exists l: F^40 on(ego, l) is true, forall false
  EXPECT_TRUE(eval(("exists l: " + f + "on(ego, l)").c_str(), b.sc));
  EXPECT_FALSE(eval(("forall l: " + f + "on(ego, l)").c_str(), b.sc));
  EXPECT_TRUE(eval(("forall l: on(ego, l) -> " + g + "F on(ego, l)").c_str(), b.sc, 12));
}

// The kept values of F, G and U are keyed by the node's free variables by name: one node shared under
// `exists x, y` and `forall y, x` (an AST built by hand; the parser does not share nodes) got the value of
// (x, y) = (0, 1) for (y, x) = (0, 1) when they were keyed by the values in scope in binding order.
TEST(Evaluator, KeptTemporalValuesBelongToTheNodesFreeVariables) {
  Builder b(2, {"ego", "c"});
  b.state({0, 1}, {0, 2});
  const FormulaPtr parsed = parse_formula(
      "(exists x, y: F (on(ego, x) & on(c, y))) & (forall y, x: (y = 0 & x = 1) -> !F (on(ego, x) & on(c, y)))");
  const FormulaPtr shared = parsed->children.at(0)->children.at(0);  // F (on(ego, x) & on(c, y))
  auto neg = std::make_shared<Formula>(*parsed->children.at(1)->children.at(0)->children.at(1));
  neg->children.at(0) = shared;
  auto implication = std::make_shared<Formula>(*parsed->children.at(1)->children.at(0));
  implication->children.at(1) = neg;
  auto forall = std::make_shared<Formula>(*parsed->children.at(1));
  forall->children.at(0) = implication;
  auto root = std::make_shared<Formula>(*parsed);
  root->children.at(1) = forall;
  EXPECT_TRUE(holds(*parsed, b.sc));
  EXPECT_TRUE(holds(*root, b.sc));
}

// left(l1, l2) is l1 + 1 = l2, also for the largest lane number the parser takes (l1 + 1 overflowed an int).
TEST(Evaluator, LeftOfTheLargestLaneNumber) {
  Builder b(3, {"ego", "c"});
  b.state({1, 1}, {0, 2});
  EXPECT_FALSE(eval("left(2147483647, 0)", b.sc));
  EXPECT_TRUE(eval("left(1, 2)", b.sc));
  EXPECT_FALSE(eval("left(2, 3)", b.sc));  // lane 3 is not on the road
}

// The utilities are ints, bounded one by one; their sum is checked (2200 of 1e6 wrapped to -2094967296).
TEST(Evaluator, APreferenceSumBeyondAnIntIsAnInputError) {
  Builder b(3, {"ego", "c"});
  b.state({1, 1}, {0, 2});
  std::vector<Preference> prefs;
  for (int i = 0; i < 2200; ++i) prefs.push_back({1000000, parse_formula("true"), "test"});
  EXPECT_THROW(preference_utility(prefs, b.sc), lgl::InputError);
  prefs.resize(2000);
  EXPECT_EQ(preference_utility(prefs, b.sc), 2000000000);
}

TEST(Evaluator, IllFormedScenarioIsAnInputError) {
  Scenario sc = overtake(Action::kCutRight, 2);
  sc.actions.pop_back();
  EXPECT_THROW(eval("true", sc), lgl::InputError);
}

// Semantic identities of LTLf and first-order logic, on random formulas and scenarios: an oracle
// that does not depend on how each operator is implemented.
TEST(Evaluator, IdentitiesOnRandomFormulas) {
  FormulaGenerator::Options o;
  o.max_depth = 4;
  o.car_constants = {"ego", "c1", "c2"};
  o.max_lane_constant = 3;
  FormulaGenerator gen(99, o);
  std::mt19937 rng(5);
  using Op = Formula::Op;
  auto mk = [](Op op, std::vector<FormulaPtr> kids) {
    auto f = std::make_shared<Formula>();
    f->op = op;
    f->children = std::move(kids);
    return FormulaPtr(f);
  };
  const FormulaPtr t = mk(Op::kTrue, {});
  for (int k = 0; k < 400; ++k) {
    const Scenario sc = test_util::random_scenario(rng, 3, {"ego", "c1", "c2"}, k % 4);
    const FormulaPtr p = gen.formula(), q = gen.formula();
    for (std::size_t i = 0; i <= sc.length(); ++i) {
      const bool hp = holds(*p, sc, i), hq = holds(*q, sc, i);
      ASSERT_EQ(holds(*mk(Op::kFinally, {p}), sc, i), holds(*mk(Op::kUntil, {t, p}), sc, i)) << to_string(*p);
      ASSERT_EQ(holds(*mk(Op::kGlobally, {p}), sc, i),
                !holds(*mk(Op::kFinally, {mk(Op::kNot, {p})}), sc, i)) << to_string(*p);
      ASSERT_EQ(holds(*mk(Op::kNext, {p}), sc, i), i < sc.length() && holds(*p, sc, i + 1));
      // p U q  <=>  q | (p & X (p U q))
      const FormulaPtr until = mk(Op::kUntil, {p, q});
      ASSERT_EQ(holds(*until, sc, i), hq || (hp && i < sc.length() && holds(*until, sc, i + 1)));
      ASSERT_EQ(holds(*mk(Op::kIff, {p, q}), sc, i), hp == hq);
      ASSERT_EQ(holds(*mk(Op::kImplies, {p, q}), sc, i), !hp || hq);
    }
    // exists x: phi  <=>  !forall x: !phi, on a random quantified formula.
    if (p->op == Op::kForall || p->op == Op::kExists) {
      auto dual = std::make_shared<Formula>(*p);
      dual->op = p->op == Op::kForall ? Op::kExists : Op::kForall;
      dual->children = {mk(Op::kNot, {p->children[0]})};
      ASSERT_EQ(holds(*p, sc), !holds(*dual, sc)) << to_string(*p);
    }
  }
}
