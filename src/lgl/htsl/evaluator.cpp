#include "lgl/htsl/evaluator.hpp"

#include <limits>
#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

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
        return l1 >= 0 && l2 < sc_.num_lanes && static_cast<long long>(l1) + 1 == l2;  // l1 may be INT_MAX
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
      case Op::kGlobally:
      case Op::kUntil: return temporal(f, i);
      case Op::kForall:
      case Op::kExists: return quantify(f, 0, i);
    }
    throw lgl::InputError("formula: unknown operator");
  }

 private:
  // F, G and U range over the steps i..n. Each value is kept per step and per value of the node's free
  // variables: evaluated afresh, k nested operators cost C(k + n, n) evaluations of the innermost (30 nested F
  // over 12 steps: ~1e10, a hang), kept they cost k * n^2. Only the free variables: keyed by every binding in
  // scope, a subformula under 8 quantified variables it does not use was kept 5^8 times over (1.5 GB).
  bool temporal(const Formula& f, std::size_t i) {
    const std::vector<std::string>& free = free_variables(f);
    std::vector<int> bindings;
    bindings.reserve(free.size());
    for (const std::string& name : free) bindings.push_back(lookup_name(name));
    auto key = std::make_tuple(&f, i, std::move(bindings));
    if (const auto it = temporal_values_.find(key); it != temporal_values_.end()) return it->second;
    const bool value = temporal_value(f, i);
    temporal_values_.emplace(std::move(key), value);
    return value;
  }

  bool temporal_value(const Formula& f, std::size_t i) {
    switch (f.op) {
      case Op::kFinally:
        for (std::size_t j = i; j <= n_; ++j)
          if (eval(*f.children.at(0), j)) return true;
        return false;
      case Op::kGlobally:
        for (std::size_t j = i; j <= n_; ++j)
          if (!eval(*f.children.at(0), j)) return false;
        return true;
      default:  // kUntil, strong on [i, n]: some j with phi2 at j and phi1 at every k in [i, j)
        for (std::size_t j = i; j <= n_; ++j) {
          if (eval(*f.children.at(1), j)) return true;
          if (!eval(*f.children.at(0), j)) return false;
        }
        return false;
    }
  }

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

  int lookup(const Term& t) const { return lookup_name(t.name); }

  int lookup_name(const std::string& name) const {
    for (auto it = env_.rbegin(); it != env_.rend(); ++it)
      if (it->first->name == name) return it->second;
    throw lgl::InputError(fmt::format("formula: free variable '{}'", name));
  }

  // The variables a node's subtree uses and does not bind itself, sorted, computed once per node.
  const std::vector<std::string>& free_variables(const Formula& f) {
    if (const auto it = free_variables_.find(&f); it != free_variables_.end()) return it->second;
    std::set<std::string> names;
    for (const Term& t : f.terms)
      if (t.kind == Term::Kind::kVariable) names.insert(t.name);
    for (const FormulaPtr& c : f.children)
      for (const std::string& name : free_variables(*c)) names.insert(name);
    for (const Variable& v : f.vars) names.erase(v.name);
    return free_variables_.emplace(&f, std::vector<std::string>(names.begin(), names.end())).first->second;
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
  // temporal(): (node, step, values of its free variables) -> truth
  std::map<std::tuple<const Formula*, std::size_t, std::vector<int>>, bool> temporal_values_;
  std::map<const Formula*, std::vector<std::string>> free_variables_;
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
  long long total = 0;  // each utility is an int: their sum may not be
  for (const Preference& p : prefs) {
    if (!p.formula) throw lgl::InputError(fmt::format("{}: preference without a formula", p.source));
    if (holds(*p.formula, sc, 0)) total += p.utility;
  }
  if (total < std::numeric_limits<int>::min() || total > std::numeric_limits<int>::max())
    throw lgl::InputError(fmt::format("preferences: the utilities earned sum to {}, beyond an int", total));
  return static_cast<int>(total);
}

}  // namespace lgl::htsl
