// HTSL formulas: the abstract syntax tree shared by the parser, printer, evaluator and the ASP compiler.
#pragma once

#include <memory>
#include <string>
#include <vector>

namespace lgl::htsl {

/// The four sorts of HTSL terms.
enum class Sort { kCar, kLane, kDist, kAction };
const char* to_string(Sort sort);

/// A term: a variable or a constant of one sort.
struct Term {
  enum class Kind {
    kVariable,   ///< `name` is the variable, `sort` its inferred sort
    kCar,        ///< car constant, `name` is the id ("ego" or another)
    kLane,       ///< lane number `value`
    kLeftmost,   ///< lane 0
    kRightmost,  ///< lane M-1 (M known only at evaluation)
    kDist,       ///< distance class `value` in -2..2
    kAction,     ///< action, `name` is one of the five action names
  };
  Kind kind = Kind::kVariable;
  Sort sort = Sort::kCar;
  std::string name;
  int value = 0;

  bool operator==(const Term&) const = default;
};

/// A bound variable of a quantifier.
struct Variable {
  std::string name;
  Sort sort = Sort::kCar;
  bool operator==(const Variable&) const = default;
};

struct Formula;
using FormulaPtr = std::shared_ptr<const Formula>;

/// One node. Atoms use `terms`; connectives and temporal operators use `children`;
/// quantifiers use `vars` and one child.
struct Formula {
  enum class Op {
    kTrue, kFalse,
    kDist,     ///< dist(c1, c2, d): terms = {c1, c2, d}
    kOn,       ///< on(c, l): terms = {c, l}
    kLeft,     ///< left(l1, l2): terms = {l1, l2}
    kOccurs,   ///< occurs(c, a): terms = {c, a}
    kEq, kNeq, ///< t1 = t2, t1 != t2 (same sort)
    kLe, kLt, kGe, kGt,  ///< distance comparisons
    kNot, kAnd, kOr, kImplies, kIff,
    kNext, kFinally, kGlobally, kUntil,
    kForall, kExists,
  };
  Op op = Op::kTrue;
  std::vector<Term> terms;
  std::vector<FormulaPtr> children;
  std::vector<Variable> vars;
};

/// Structural equality (same tree, same names).
bool equal(const Formula& a, const Formula& b);

/// True if the formula contains no X, F, G, U or occurs: a state formula, true or false of one snapshot, as a
/// goal's phi must be. `occurs` names the action done at a step, which a snapshot does not have (on a trace
/// it is false at the last step): in a goal it made two goals that agree on every snapshot answer
/// differently (review 26).
bool is_state_formula(const Formula& f);

/// The car constants the formula names (each once, in order of first appearance), e.g. {"ego", "c2"}.
std::vector<std::string> car_constants(const Formula& f);

/// Largest |u| of a preference `u : phi`, so that utility sums stay far from integer overflow.
inline constexpr int kMaxPreferenceUtility = 1000000;

/// A user preference `u : phi`.
struct Preference {
  int utility = 0;  ///< u, within ±kMaxPreferenceUtility
  FormulaPtr formula;
  std::string source;  ///< where it came from ("file:line"), for messages
};

}  // namespace lgl::htsl
