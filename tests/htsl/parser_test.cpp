#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

#include "lgl/htsl/parser.hpp"
#include "lgl/htsl/printer.hpp"
#include "random_formula.hpp"

using namespace lgl::htsl;
using lgl::htsl::test_util::FormulaGenerator;

namespace {

std::string read_file(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string data(const std::string& rel) { return read_file(std::string(LGL_DATA_DIR) + "/" + rel); }

::testing::AssertionResult round_trips(const Formula& f) {
  const std::string text = to_string(f);
  FormulaPtr back;
  try {
    back = parse_formula(text);
  } catch (const ParseError& e) {
    return ::testing::AssertionFailure() << "printed form does not parse: " << text << "\n  " << e.what();
  }
  if (!equal(f, *back)) return ::testing::AssertionFailure() << "not equal after round trip: " << text;
  if (to_string(*back) != text) return ::testing::AssertionFailure() << "printer not idempotent: " << text;
  return ::testing::AssertionSuccess();
}

bool same(std::string_view a, std::string_view b) { return equal(*parse_formula(a), *parse_formula(b)); }

}  // namespace

// ------------------------------------------------------------------ round trips

TEST(Parser, GoalFileRoundTripsAndHasTheSpecShape) {
  const FormulaPtr goal = parse_formula(data("goals/overtake_all.htsl"), "overtake_all.htsl");
  EXPECT_TRUE(round_trips(*goal));
  ASSERT_EQ(goal->op, Formula::Op::kFinally);
  EXPECT_TRUE(is_state_formula(*goal->children[0]));
  EXPECT_FALSE(is_state_formula(*goal));
  EXPECT_EQ(to_string(*goal), "F forall c: c != ego -> exists d: dist(c, ego, d) & d <= 0");
  // Sorts inferred: c is a car (c != ego), d a distance.
  const Formula& all = *goal->children[0];
  ASSERT_EQ(all.op, Formula::Op::kForall);
  EXPECT_EQ(all.vars, (std::vector<Variable>{{"c", Sort::kCar}}));
}

TEST(Parser, PreferenceFilesRoundTrip) {
  const std::vector<Preference> all = parse_preferences(data("preferences/paper.pref"), "paper.pref");
  ASSERT_EQ(all.size(), 5u);
  const int expected_u[5] = {-1, -1, 1, 1, -1};
  for (int k = 1; k <= 5; ++k) {
    const std::string name = "preferences/pf" + std::to_string(k) + ".pref";
    const std::vector<Preference> one = parse_preferences(data(name), name);
    ASSERT_EQ(one.size(), 1u) << name;
    EXPECT_EQ(one[0].utility, expected_u[k - 1]) << name;
    EXPECT_TRUE(round_trips(*one[0].formula)) << name;
    EXPECT_TRUE(equal(*one[0].formula, *all[k - 1].formula)) << name;
    // The whole entry round-trips through the preference printer too.
    const std::vector<Preference> back = parse_preferences(to_string(one[0]), "printed");
    ASSERT_EQ(back.size(), 1u);
    EXPECT_EQ(back[0].utility, one[0].utility);
    EXPECT_TRUE(equal(*back[0].formula, *one[0].formula));
  }
}

TEST(Parser, Pf1IsTheSpecFormulaWithInferredSorts) {
  const FormulaPtr pf1 = parse_preferences(data("preferences/pf1.pref"), "pf1")[0].formula;
  ASSERT_EQ(pf1->op, Formula::Op::kFinally);
  const Formula& ex = *pf1->children[0];
  ASSERT_EQ(ex.op, Formula::Op::kExists);
  EXPECT_EQ(ex.vars, (std::vector<Variable>{{"c", Sort::kCar}, {"l1", Sort::kLane}, {"l2", Sort::kLane}}));
  EXPECT_TRUE(same(to_string(*pf1),
                   "F exists c, l1, l2: c != ego & (exists d: dist(c, ego, d) & d >= 1) & on(c, l1) & on(ego, l1)"
                   " & F (dist(c, ego, 0) & on(c, l1) & on(ego, l2) & left(l1, l2))"));
}

TEST(Parser, RandomAstsRoundTrip) {
  FormulaGenerator gen(2024);
  for (int k = 0; k < 3000; ++k) {
    const FormulaPtr f = gen.formula();
    ASSERT_TRUE(round_trips(*f)) << "case " << k;
  }
}

TEST(Parser, RandomDeepAstsRoundTrip) {
  FormulaGenerator::Options o;
  o.max_depth = 12;
  FormulaGenerator gen(7, o);
  for (int k = 0; k < 300; ++k) ASSERT_TRUE(round_trips(*gen.formula())) << "case " << k;
}

// ------------------------------------------------------------------ precedence and associativity

TEST(Parser, PrecedenceTightToLoose) {
  EXPECT_TRUE(same("!on(ego, 1) & on(ego, 2)", "(!on(ego, 1)) & on(ego, 2)"));
  EXPECT_TRUE(same("! X on(ego, 1)", "!(X on(ego, 1))"));
  EXPECT_TRUE(same("X on(ego, 1) U on(ego, 2)", "(X on(ego, 1)) U on(ego, 2)"));
  EXPECT_TRUE(same("F on(ego, 1) U on(ego, 2)", "(F on(ego, 1)) U on(ego, 2)"));
  EXPECT_TRUE(same("true U false & true", "(true U false) & true"));
  EXPECT_TRUE(same("true & false | true", "(true & false) | true"));
  EXPECT_TRUE(same("true | false -> true", "(true | false) -> true"));
  EXPECT_TRUE(same("true -> false <-> true", "(true -> false) <-> true"));
  EXPECT_FALSE(same("true & false | true", "true & (false | true)"));
}

TEST(Parser, Associativity) {
  EXPECT_TRUE(same("true -> false -> true", "true -> (false -> true)"));   // right
  EXPECT_TRUE(same("true U false U true", "true U (false U true)"));       // right
  EXPECT_TRUE(same("true & false & true", "(true & false) & true"));       // left
  EXPECT_TRUE(same("true | false | true", "(true | false) | true"));       // left
  EXPECT_TRUE(same("true <-> false <-> true", "(true <-> false) <-> true"));  // left
  EXPECT_FALSE(same("true -> false -> true", "(true -> false) -> true"));
}

TEST(Parser, QuantifierBodyReachesFarRight) {
  EXPECT_TRUE(same("forall c: on(c, 1) | on(c, 2) -> true", "forall c: (on(c, 1) | on(c, 2) -> true)"));
  EXPECT_TRUE(same("true & exists c: on(c, 1) | on(c, 2)", "true & (exists c: (on(c, 1) | on(c, 2)))"));
  EXPECT_TRUE(same("!forall c: on(c, 1) & true", "!(forall c: (on(c, 1) & true))"));
}

TEST(Parser, PrinterUsesMinimalParentheses) {
  auto norm = [](const char* s) { return to_string(*parse_formula(s)); };
  EXPECT_EQ(norm("((on(ego,1)) & (on(ego,2))) & on(ego, 3)"), "on(ego, 1) & on(ego, 2) & on(ego, 3)");
  EXPECT_EQ(norm("on(ego,1) & (on(ego,2) & on(ego, 3))"), "on(ego, 1) & (on(ego, 2) & on(ego, 3))");
  EXPECT_EQ(norm("(true | false) & true"), "(true | false) & true");
  EXPECT_EQ(norm("true -> (false -> true)"), "true -> false -> true");
  EXPECT_EQ(norm("(true -> false) -> true"), "(true -> false) -> true");
  EXPECT_EQ(norm("(forall c: on(c, 1)) & true"), "(forall c: on(c, 1)) & true");
  EXPECT_EQ(norm("true & (forall c: on(c, 1))"), "true & forall c: on(c, 1)");
  EXPECT_EQ(norm("F (exists c: on(c, 1)) | true"), "F (exists c: on(c, 1)) | true");
  EXPECT_EQ(norm("!(ego = c1)"), "!(ego = c1)");
  EXPECT_EQ(norm("G !(X true)"), "G !X true");
  EXPECT_EQ(norm("exists d: dist(ego,c1,d)&d>=-1"), "exists d: dist(ego, c1, d) & d >= -1");
  EXPECT_EQ(norm("on(ego, leftmost) | on(ego, rightmost)"), "on(ego, leftmost) | on(ego, rightmost)");
  EXPECT_EQ(norm("occurs(ego, cut_left) & d_c = ego"), "occurs(ego, cut_left) & d_c = ego");
}

TEST(Parser, SignedNumbersAndContinuationAcrossLines) {
  EXPECT_TRUE(same("exists d: dist(c1, ego, d) & d >= +1", "exists d: dist(c1, ego, d) & d >= 1"));
  EXPECT_TRUE(same("exists d: dist(c1, ego, d) &\n-1 <= d  # comment\n", "exists d: dist(c1, ego, d) & -1 <= d"));
  EXPECT_TRUE(same("exists d: dist(c1, ego, d) & d<-1", "exists d: dist(c1, ego, d) & d < -1"));
}

// ------------------------------------------------------------------ sorts and constants

TEST(Parser, SortInferenceFromEveryPosition) {
  const FormulaPtr f = parse_formula("exists x, y, d, a, l: x = y & on(y, 2) & l = 3 & on(ego, l) & "
                                     "occurs(x, a) & dist(x, ego, d)");
  ASSERT_EQ(f->op, Formula::Op::kExists);
  EXPECT_EQ(f->vars, (std::vector<Variable>{{"x", Sort::kCar}, {"y", Sort::kCar}, {"d", Sort::kDist},
                                            {"a", Sort::kAction}, {"l", Sort::kLane}}));
  EXPECT_TRUE(round_trips(*f));
  // Unification through '=' decides a sort used before the sort-giving atom, and numbers take the
  // variable's sort: here 2 is a lane, in the second formula a distance.
  const FormulaPtr lane = parse_formula("exists x, y: x = y & y = 2 & on(ego, x)");
  EXPECT_EQ(lane->vars[0].sort, Sort::kLane);
  EXPECT_EQ(lane->vars[1].sort, Sort::kLane);
  const Formula* eq = lane->children[0]->children[0]->children[1].get();  // y = 2
  ASSERT_EQ(eq->op, Formula::Op::kEq);
  EXPECT_EQ(eq->terms[1].kind, Term::Kind::kLane);
  const FormulaPtr dist = parse_formula("exists x: x = 2 & dist(ego, ego, x)");
  EXPECT_EQ(dist->children[0]->children[0]->terms[1].kind, Term::Kind::kDist);
}

TEST(Parser, ShadowingAndCarConstants) {
  // Inner x is a lane, outer x a car; c9 is bound nowhere, so it is a car constant.
  const FormulaPtr f = parse_formula("exists x: on(x, 1) & (exists x: on(c9, x))");
  EXPECT_EQ(f->vars[0].sort, Sort::kCar);
  const Formula& inner = *f->children[0]->children[1];
  EXPECT_EQ(inner.vars[0].sort, Sort::kLane);
  EXPECT_EQ(inner.children[0]->terms[0].kind, Term::Kind::kCar);
  EXPECT_EQ(inner.children[0]->terms[0].name, "c9");
  // An identifier named like a car becomes a variable once bound.
  const FormulaPtr g = parse_formula("forall c1: on(c1, 0)");
  EXPECT_EQ(g->children[0]->terms[0].kind, Term::Kind::kVariable);
  EXPECT_TRUE(round_trips(*f));
}

struct BadInput {
  const char* text;
  int line;
  int column;
  const char* fragment;
};

class ParserErrors : public ::testing::TestWithParam<BadInput> {};

TEST_P(ParserErrors, NamesLineColumnAndExpectation) {
  const BadInput& b = GetParam();
  try {
    parse_formula(b.text, "f.htsl");
    FAIL() << "no error for: " << b.text;
  } catch (const ParseError& e) {
    EXPECT_EQ(e.line, b.line) << e.what();
    EXPECT_EQ(e.column, b.column) << e.what();
    EXPECT_NE(e.message.find(b.fragment), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()),
              "f.htsl:" + std::to_string(b.line) + ":" + std::to_string(b.column) + ": " + e.message);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Malformed, ParserErrors,
    ::testing::Values(
        BadInput{"", 1, 1, "no formula: the input is empty or holds only comments"},
        BadInput{"# a comment\n\n  # and another\n", 1, 1, "no formula: the input is empty or holds only comments"},
        BadInput{"dist(c1, ego, )", 1, 15, "unexpected ')', expected a distance"},
        BadInput{"on(ego, 1", 1, 10, "unexpected end of input, expected ')'"},
        BadInput{"F (on(ego, 1)", 1, 14, "expected ')'"},
        BadInput{"on(ego, -1)", 1, 9, "lane number must be non-negative"},
        BadInput{"dist(ego, c1, 3)", 1, 15, "distance constant '3' is out of range"},
        BadInput{"exists d: dist(c1, ego, d) & d > -3", 1, 34, "distance constant '-3' is out of range"},
        BadInput{"d <= 1", 1, 1, "unknown identifier 'd'"},
        BadInput{"on(ego, l)", 1, 9, "unknown identifier 'l' (not a bound variable), expected a lane"},
        BadInput{"forall x: on(x, 1) &", 1, 21, "unexpected end of input, expected a formula"},
        BadInput{"exists : on(ego, 1)", 1, 8, "unexpected ':', expected a variable name"},
        BadInput{"forall x y: on(x, 1)", 1, 10, "unexpected 'y', expected ',' or ':'"},
        BadInput{"on(ego, 1) on(ego, 2)", 1, 12, "unexpected 'on', expected an operator or the end of the formula"},
        BadInput{"on(ego, 1) $ true", 1, 12, "unexpected character '$'"},
        BadInput{"ego - c1", 1, 5, "expected '->' or a number"},
        BadInput{"forall ego: true", 1, 8, "unexpected 'ego', expected a variable name"},
        BadInput{"occurs(ego, jump)", 1, 13, "unknown identifier 'jump' (not a bound variable), expected an action"},
        BadInput{"on(leftmost, 1)", 1, 4, "unexpected 'leftmost' (a lane), expected a car"},
        BadInput{"1 = 2", 1, 3, "cannot tell whether '1 = 2' compares lanes or distances"},
        BadInput{"ego = keep", 1, 5, "'=' compares a car with an action"},
        BadInput{"99999999999 = ego", 1, 1, "number '99999999999' is out of range"},
        BadInput{"forall x, x: on(x, 1)", 1, 11, "variable 'x' is bound twice"},
        BadInput{"(on(ego, 1)))", 1, 13, "unexpected ')'"},
        BadInput{"X", 1, 2, "unexpected end of input, expected a formula"},
        BadInput{"ego", 1, 4, "unexpected end of input, expected a comparison"},
        BadInput{"U on(ego, 1)", 1, 1, "unexpected 'U', expected a formula"},
        BadInput{"F (on(ego, 1) &\n   on(ego, 2) &&\n on(ego, 3))", 2, 16, "unexpected '&', expected a formula"},
        BadInput{"on(ego, 5x)", 1, 9, "unexpected character 'x' after number '5'"},
        BadInput{"dist(ego c1, 0)", 1, 10, "unexpected 'c1', expected ',' in dist(...)"},
        BadInput{"on ego", 1, 4, "unexpected 'ego', expected '(' after 'on'"},
        BadInput{"true U", 1, 7, "unexpected end of input, expected a formula"},
        BadInput{"ego <= c1", 1, 1, "'ego' is a car, but '<=' compares distances"},
        BadInput{"exists x: occurs(ego, x) & x = 1", 1, 32, "number '1' compared with variable 'x', which is an action"},
        BadInput{"exists l: on(ego, l) & l = -1", 1, 28, "lane number must be non-negative"},
        BadInput{"on(ego, 1) & \x01", 1, 14, "unexpected byte 0x01"},
        // An unbound name beside '=' is read as a car id; the error says so (it blamed the sorts alone).
        BadInput{"l = 1", 1, 3, "'=' compares a car with a number ('l' is not a bound variable, so it is read as a car id)"},
        BadInput{"exists x: on(ego, x) & x = l", 1, 24,
                 "variable 'x' is used as a car here but as a lane at 1:19 ('l' is not a bound variable"},
        // At most 64 variables in one quantifier (80,000 took 7 s to parse: the duplicate check is quadratic).
        BadInput{"exists v1, v2, v3, v4, v5, v6, v7, v8, v9, v10, v11, v12, v13, v14, v15, v16, v17, v18, v19, v20, "
                 "v21, v22, v23, v24, v25, v26, v27, v28, v29, v30, v31, v32, v33, v34, v35, v36, v37, v38, v39, v40, "
                 "v41, v42, v43, v44, v45, v46, v47, v48, v49, v50, v51, v52, v53, v54, v55, v56, v57, v58, v59, v60, "
                 "v61, v62, v63, v64, v65: on(v1, 0)",
                 1, 319, "more than 64 variables in one quantifier"}),
    [](const ::testing::TestParamInfo<BadInput>& info) { return "case" + std::to_string(info.index); });

TEST(Parser, SortErrors) {
  auto error = [](const char* text) -> ParseError {
    try {
      parse_formula(text, "s");
    } catch (const ParseError& e) {
      return e;
    }
    ADD_FAILURE() << "no error for " << text;
    return ParseError("", 0, 0, "");
  };
  ParseError e = error("exists x: true");
  EXPECT_EQ(e.column, 8);
  EXPECT_NE(e.message.find("variable 'x' has no sort"), std::string::npos) << e.what();
  e = error("forall x, y: x = y");  // unified, but still no sort
  EXPECT_EQ(e.column, 8);
  EXPECT_NE(e.message.find("variable 'x' has no sort"), std::string::npos) << e.what();
  e = error("exists x: x = 1");  // a number is a lane or a distance: no sort
  EXPECT_NE(e.message.find("has no sort"), std::string::npos) << e.what();
  // Two sorts: both named, and where the first came from.
  e = error("exists x: on(x, 1) & on(ego, x)");
  EXPECT_EQ(e.line, 1);
  EXPECT_EQ(e.column, 30);
  EXPECT_NE(e.message.find("variable 'x' is used as a lane here but as a car at 1:14"), std::string::npos) << e.what();
  e = error("exists d: dist(ego, c1, d) &\n  occurs(c1, d)");
  EXPECT_EQ(e.line, 2);
  EXPECT_EQ(e.column, 14);
  EXPECT_NE(e.message.find("as an action here but as a distance at 1:25"), std::string::npos) << e.what();
  e = error("forall x, l: on(x, l) & x = l");
  EXPECT_EQ(e.column, 27);
  EXPECT_NE(e.message.find("variable 'x' (a car from 1:17) with variable 'l' (a lane from 1:20)"),
            std::string::npos)
      << e.what();
}

TEST(Parser, NestingLimitIsAnErrorNotACrash) {
  const std::string parens = std::string(600, '(') + "true" + std::string(600, ')');
  EXPECT_THROW(parse_formula(parens), ParseError);
  EXPECT_THROW(parse_formula(std::string(600, '(')), ParseError);
  EXPECT_THROW(parse_formula(std::string(100, '!') + "true"), ParseError);  // tree depth 101
  EXPECT_NO_THROW(parse_formula(std::string(99, '!') + "true"));            // tree depth 100
  std::string chain = "true";
  for (int i = 0; i < 300; ++i) chain += " & true";
  EXPECT_THROW(parse_formula(chain), ParseError);
  std::string implies = "true";
  for (int i = 0; i < 300; ++i) implies += " -> true";
  EXPECT_THROW(parse_formula(implies), ParseError);
  // Within the limit all is fine; the limit is exact (500 parentheses pass, 501 do not).
  EXPECT_NO_THROW(parse_formula(std::string(500, '(') + "true" + std::string(500, ')')));
  EXPECT_THROW(parse_formula(std::string(501, '(') + "true" + std::string(501, ')')), ParseError);
  // A maximal-depth tree whose printed form needs extra parentheses still parses back.
  std::string quants = "ego = c1";
  for (int i = 0; i < 33; ++i) quants = "!(forall x" + std::to_string(i) + ": on(x" + std::to_string(i) + ", 0) & " + quants + ")";
  const FormulaPtr deep = parse_formula(quants);  // depth 1 + 3 * 33 = 100, the limit
  EXPECT_THROW(parse_formula("!" + quants), ParseError);
  EXPECT_TRUE(round_trips(*deep));
}

// ------------------------------------------------------------------ preference files

TEST(Preferences, MultiLineEntriesWithComments) {
  const char* text =
      "# header comment\n"
      "-1 : F on(ego, 0)   # trailing comment\n"
      "   & X on(ego, 1)\n"
      "# between entries\n"
      "+2 :\n"
      "  G (on(ego, 1) |\n"
      "     on(ego, 2))\n"
      "3 : exists d: dist(c1, ego, d) &\n"
      "-1 <= d\n";
  const std::vector<Preference> p = parse_preferences(text, "my.pref");
  ASSERT_EQ(p.size(), 3u);
  EXPECT_EQ(p[0].utility, -1);
  EXPECT_EQ(p[1].utility, 2);
  EXPECT_EQ(p[2].utility, 3);
  EXPECT_EQ(p[0].source, "my.pref:2");
  EXPECT_EQ(p[1].source, "my.pref:5");
  EXPECT_EQ(p[2].source, "my.pref:8");
  EXPECT_TRUE(equal(*p[0].formula, *parse_formula("F on(ego, 0) & X on(ego, 1)")));
  EXPECT_TRUE(equal(*p[1].formula, *parse_formula("G (on(ego, 1) | on(ego, 2))")));
  EXPECT_TRUE(equal(*p[2].formula, *parse_formula("exists d: dist(c1, ego, d) & -1 <= d")));
  EXPECT_TRUE(parse_preferences("# only comments\n\n", "x").empty());
}

TEST(Preferences, ErrorsPointAtTheRightLine) {
  auto error = [](const char* text) -> ParseError {
    try {
      parse_preferences(text, "p.pref");
    } catch (const ParseError& e) {
      return e;
    }
    ADD_FAILURE() << "no error for " << text;
    return ParseError("", 0, 0, "");
  };
  ParseError e = error("# c\n1 : on(ego, 1)\n2 : on(ego,\n# comment\n3 : true\n");
  EXPECT_EQ(e.line, 3);
  EXPECT_EQ(e.column, 12);
  EXPECT_NE(e.message.find("unexpected end of entry, expected a lane"), std::string::npos) << e.what();
  EXPECT_EQ(std::string(e.what()).rfind("p.pref:3:12: ", 0), 0u) << e.what();

  e = error("1 : on(ego, 1)\n  on(ego, 2)\n");
  EXPECT_EQ(e.line, 2);
  EXPECT_EQ(e.column, 3);
  EXPECT_NE(e.message.find("expected an operator or the end of the entry"), std::string::npos) << e.what();

  e = error("on(ego, 1)\n");
  EXPECT_EQ(e.line, 1);
  EXPECT_EQ(e.column, 1);
  EXPECT_NE(e.message.find("expected a preference entry"), std::string::npos) << e.what();

  e = error("1 :\n2 : true\n");
  EXPECT_EQ(e.line, 1);
  EXPECT_EQ(e.column, 4);
  EXPECT_NE(e.message.find("unexpected end of entry, expected a formula"), std::string::npos) << e.what();

  e = error("1 : true\n\n\n-5 : exists x: true\n");
  EXPECT_EQ(e.line, 4);
  EXPECT_EQ(e.column, 13);
  EXPECT_NE(e.message.find("has no sort"), std::string::npos) << e.what();
}

TEST(Preferences, DetectsPreferenceFiles) {
  EXPECT_TRUE(looks_like_preferences("# c\n -1 : true"));
  EXPECT_TRUE(looks_like_preferences("3: true"));
  EXPECT_FALSE(looks_like_preferences("F on(ego, 1)"));
  EXPECT_FALSE(looks_like_preferences("1 <= 2"));
  EXPECT_FALSE(looks_like_preferences("$$$"));
  EXPECT_FALSE(looks_like_preferences(""));
}

TEST(Formula, EqualDistinguishesNamesSortsAndShape) {
  EXPECT_TRUE(same("forall x: on(x, 1)", "forall x: (on(x, 1))"));
  EXPECT_FALSE(same("forall x: on(x, 1)", "forall y: on(y, 1)"));          // variable names
  EXPECT_FALSE(same("exists x: on(ego, x)", "exists x: on(x, 0)"));        // sorts differ
  EXPECT_FALSE(same("on(ego, 1)", "on(ego, 2)"));                          // constants
  EXPECT_FALSE(same("on(ego, 0)", "on(ego, leftmost)"));                   // same lane, other term
  EXPECT_FALSE(same("forall x, y: on(x, 1) & on(y, 1)", "forall x: forall y: on(x, 1) & on(y, 1)"));
  EXPECT_FALSE(same("true & false", "true | false"));
  EXPECT_STREQ(to_string(Sort::kCar), "car");
  EXPECT_STREQ(to_string(Sort::kLane), "lane");
  EXPECT_STREQ(to_string(Sort::kDist), "distance");
  EXPECT_STREQ(to_string(Sort::kAction), "action");
}

// A state formula is true or false of one snapshot: no temporal operator, and no occurs (a step's action).
TEST(Formula, StateFormulaHasNoTemporalOperatorNorOccurs) {
  EXPECT_TRUE(is_state_formula(*parse_formula("forall c: c != ego -> exists d: dist(c, ego, d) & d <= 0")));
  EXPECT_FALSE(is_state_formula(*parse_formula("occurs(ego, keep) <-> !true")));
  EXPECT_FALSE(is_state_formula(*parse_formula("on(ego, 0) & exists a: occurs(ego, a)")));
  EXPECT_FALSE(is_state_formula(*parse_formula("forall c: X on(c, 1)")));
  EXPECT_FALSE(is_state_formula(*parse_formula("true & (true U false)")));
  EXPECT_FALSE(is_state_formula(*parse_formula("!G true")));
  EXPECT_FALSE(is_state_formula(*parse_formula("exists l: on(ego, l) | F on(ego, 0)")));
}
