#include "lgl/htsl/evaluator.hpp"

#include <stdexcept>
#include <string>
#include <utility>

#include <fmt/format.h>

#include "lgl/util/error.hpp"

namespace lgl::htsl {

namespace {

using Op = Formula::Op;

class Evaluator {
 public:
  explicit Evaluator(const Scenario& sc) : sc_(sc), n_(sc.length()) {}

  // Every car constant must name a car of the scenario, reached or not, so that a typo is an
  // error rather than a silently false atom.
  void check_constants(const Formula& f) const {
    for (const Term& t : f.terms)
      if (t.kind == Term::Kind::kCar && !sc_.car_index(t.name))
        throw lgl::InputError(fmt::format("formula names car '{}', which is not in the scenario (cars: {})", t.name,
                                          fmt::join(sc_.cars, ", ")));
    for (const FormulaPtr& c : f.children) {
      if (!c) throw lgl::InputError("formula: malformed node without child");
      check_constants(*c);
    }
  }

  bool eval(const Formula& f, std::size_t i) {
    switch (f.op) {
      case Op::kTrue: return true;
      case Op::kFalse: return false;
      case Op::kDist:
        return sc_.states[i].d(car(f.terms.at(0)), car(f.terms.at(1))) == value(f.terms.at(2));
      case Op::kOn: return sc_.states[i].lane[car(f.terms.at(0))] == value(f.terms.at(1));
      case Op::kLeft: {
        const int l1 = value(f.terms.at(0)), l2 = value(f.terms.at(1));
        return l1 >= 0 && l2 < sc_.num_lanes && l1 + 1 == l2;
      }
      case Op::kOccurs:
        return i < n_ && static_cast<int>(sc_.actions[i][car(f.terms.at(0))]) == value(f.terms.at(1));
      case Op::kEq: return value(f.terms.at(0)) == value(f.terms.at(1));
      case Op::kNeq: return value(f.terms.at(0)) != value(f.terms.at(1));
      case Op::kLe: return value(f.terms.at(0)) <= value(f.terms.at(1));
      case Op::kLt: return value(f.terms.at(0)) < value(f.terms.at(1));
      case Op::kGe: return value(f.terms.at(0)) >= value(f.terms.at(1));
      case Op::kGt: return value(f.terms.at(0)) > value(f.terms.at(1));
      case Op::kNot: return !eval(*f.children.at(0), i);
      case Op::kAnd: return eval(*f.children.at(0), i) && eval(*f.children.at(1), i);
      case Op::kOr: return eval(*f.children.at(0), i) || eval(*f.children.at(1), i);
      case Op::kImplies: return !eval(*f.children.at(0), i) || eval(*f.children.at(1), i);
      case Op::kIff: return eval(*f.children.at(0), i) == eval(*f.children.at(1), i);
      case Op::kNext: return i < n_ && eval(*f.children.at(0), i + 1);
      case Op::kFinally:
        for (std::size_t j = i; j <= n_; ++j)
          if (eval(*f.children.at(0), j)) return true;
        return false;
      case Op::kGlobally:
        for (std::size_t j = i; j <= n_; ++j)
          if (!eval(*f.children.at(0), j)) return false;
        return true;
      case Op::kUntil:
        // Strong until on [i, n]: some j with phi2 at j and phi1 at every k in [i, j).
        for (std::size_t j = i; j <= n_; ++j) {
          if (eval(*f.children.at(1), j)) return true;
          if (!eval(*f.children.at(0), j)) return false;
        }
        return false;
      case Op::kForall:
      case Op::kExists: return quantify(f, 0, i);
    }
    throw lgl::InputError("formula: unknown operator");
  }

 private:
  // Binds f.vars[k..] in turn; forall = no counterexample, exists = some witness.
  bool quantify(const Formula& f, std::size_t k, std::size_t i) {
    if (k == f.vars.size()) {
      // A plain evaluator binds every variable before the body can cut the search short, so a short
      // formula over many variables meant hours (9 lane variables over 16 lanes): an error instead.
      if (++assignments_ > kMaxQuantifierAssignments)
        throw lgl::InputError(fmt::format("formula: more than {} variable assignments of its quantifiers; "
                                          "quantify fewer variables at once",
                                          kMaxQuantifierAssignments));
      return eval(*f.children.at(0), i);
    }
    const bool forall = f.op == Op::kForall;
    int lo = 0, hi = 0;
    switch (f.vars[k].sort) {
      case Sort::kCar: hi = static_cast<int>(sc_.cars.size()) - 1; break;
      case Sort::kLane: hi = sc_.num_lanes - 1; break;
      case Sort::kDist: lo = -2; hi = 2; break;
      case Sort::kAction: hi = static_cast<int>(kAllActions.size()) - 1; break;
    }
    env_.emplace_back(&f.vars[k], 0);
    for (int v = lo; v <= hi; ++v) {
      env_.back().second = v;
      const bool r = quantify(f, k + 1, i);
      if (r != forall) {
        env_.pop_back();
        return r;
      }
    }
    env_.pop_back();
    return forall;
  }

  int lookup(const Term& t) const {
    for (auto it = env_.rbegin(); it != env_.rend(); ++it)
      if (it->first->name == t.name) return it->second;
    throw lgl::InputError(fmt::format("formula: free variable '{}'", t.name));
  }

  std::size_t car(const Term& t) const {
    if (t.kind == Term::Kind::kVariable) return static_cast<std::size_t>(lookup(t));
    if (t.kind != Term::Kind::kCar) throw lgl::InputError("formula: expected a car term");
    // check_constants ran before, so the id is known.
    return *sc_.car_index(t.name);
  }

  int value(const Term& t) const {
    switch (t.kind) {
      case Term::Kind::kVariable: return lookup(t);
      case Term::Kind::kCar: return static_cast<int>(car(t));
      case Term::Kind::kLane:
      case Term::Kind::kDist: return t.value;
      case Term::Kind::kLeftmost: return 0;
      case Term::Kind::kRightmost: return sc_.num_lanes - 1;
      case Term::Kind::kAction: {
        const std::optional<Action> a = parse_action(t.name);
        if (!a) throw lgl::InputError(fmt::format("formula: unknown action '{}'", t.name));
        return static_cast<int>(*a);
      }
    }
    throw lgl::InputError("formula: unknown term");
  }

  const Scenario& sc_;
  std::size_t n_;
  std::vector<std::pair<const Variable*, int>> env_;
  long long assignments_ = 0;  // bodies of quantifiers evaluated so far in this call
};

}  // namespace

bool holds(const Formula& f, const Scenario& sc, std::size_t step) {
  try {
    validate(sc);
  } catch (const std::invalid_argument& e) {
    throw lgl::InputError(e.what());
  }
  if (step > sc.length())
    throw lgl::InputError(fmt::format("step {} is beyond the scenario's last step {}", step, sc.length()));
  Evaluator ev(sc);
  ev.check_constants(f);
  return ev.eval(f, step);
}

int preference_utility(const std::vector<Preference>& prefs, const Scenario& sc) {
  int total = 0;
  for (const Preference& p : prefs) {
    if (!p.formula) throw lgl::InputError(fmt::format("{}: preference without a formula", p.source));
    if (holds(*p.formula, sc, 0)) total += p.utility;
  }
  return total;
}

}  // namespace lgl::htsl
