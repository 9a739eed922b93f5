// Test helper: random well-sorted HTSL ASTs and random logical scenarios (seeded, deterministic).
#pragma once

#include <memory>
#include <random>
#include <string>
#include <vector>

#include "lgl/htsl/formula.hpp"
#include "lgl/htsl/model.hpp"

namespace lgl::htsl::test_util {

class FormulaGenerator {
 public:
  struct Options {
    int max_depth = 6;
    bool temporal = true;        ///< allow X F G U
    std::vector<std::string> car_constants{"ego", "c1", "c2"};
    int max_lane_constant = 5;   ///< lane numbers 0..max
  };

  FormulaGenerator(unsigned seed, Options options) : rng_(seed), opt_(std::move(options)) {}
  explicit FormulaGenerator(unsigned seed) : FormulaGenerator(seed, Options{}) {}

  FormulaPtr formula() {
    scope_.clear();
    return gen(opt_.max_depth);
  }

 private:
  using Op = Formula::Op;

  int pick(int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng_); }
  bool coin(double p = 0.5) { return std::bernoulli_distribution(p)(rng_); }

  static FormulaPtr node(Op op, std::vector<FormulaPtr> kids = {}, std::vector<Term> terms = {}) {
    auto f = std::make_shared<Formula>();
    f->op = op;
    f->children = std::move(kids);
    f->terms = std::move(terms);
    return f;
  }

  // Innermost binding of each name that is in scope.
  std::vector<Variable> visible() const {
    std::vector<Variable> out;
    for (auto it = scope_.rbegin(); it != scope_.rend(); ++it) {
      bool shadowed = false;
      for (const Variable& v : out) shadowed = shadowed || v.name == it->name;
      if (!shadowed) out.push_back(*it);
    }
    return out;
  }

  bool name_visible(const std::string& name) const {
    for (const Variable& v : scope_)
      if (v.name == name) return true;
    return false;
  }

  std::vector<Variable> visible_of(Sort s) const {
    std::vector<Variable> out;
    for (const Variable& v : visible())
      if (v.sort == s) out.push_back(v);
    return out;
  }

  static Term var_term(const Variable& v) { return Term{Term::Kind::kVariable, v.sort, v.name, 0}; }

  Term constant(Sort s) {
    switch (s) {
      case Sort::kCar: {
        for (int tries = 0; tries < 10; ++tries) {
          const std::string& name = opt_.car_constants[pick(0, static_cast<int>(opt_.car_constants.size()) - 1)];
          if (!name_visible(name)) return Term{Term::Kind::kCar, Sort::kCar, name, 0};
        }
        return Term{Term::Kind::kCar, Sort::kCar, "ego", 0};
      }
      case Sort::kLane: {
        const int k = pick(0, 4);
        if (k == 0) return Term{Term::Kind::kLeftmost, Sort::kLane, "", 0};
        if (k == 1) return Term{Term::Kind::kRightmost, Sort::kLane, "", 0};
        return Term{Term::Kind::kLane, Sort::kLane, "", pick(0, opt_.max_lane_constant)};
      }
      case Sort::kDist: return Term{Term::Kind::kDist, Sort::kDist, "", pick(-2, 2)};
      case Sort::kAction:
        return Term{Term::Kind::kAction, Sort::kAction, std::string(to_string(kAllActions[pick(0, 4)])), 0};
    }
    return {};
  }

  Term term(Sort s) {
    const std::vector<Variable> vs = visible_of(s);
    if (!vs.empty() && coin(0.6)) return var_term(vs[pick(0, static_cast<int>(vs.size()) - 1)]);
    return constant(s);
  }

  // An atom that fixes the sort of v (so that no bound variable is left without a sort).
  static FormulaPtr anchor(const Variable& v) {
    const Term t = var_term(v);
    const Term ego{Term::Kind::kCar, Sort::kCar, "ego", 0};
    switch (v.sort) {
      case Sort::kCar: return node(Op::kOn, {}, {t, Term{Term::Kind::kLane, Sort::kLane, "", 0}});
      case Sort::kLane: return node(Op::kOn, {}, {ego, t});
      case Sort::kDist: return node(Op::kDist, {}, {ego, ego, t});
      case Sort::kAction: return node(Op::kOccurs, {}, {ego, t});
    }
    return nullptr;
  }

  FormulaPtr atom() {
    switch (pick(0, 8)) {
      case 0: return node(coin() ? Op::kTrue : Op::kFalse);
      case 1: return node(Op::kDist, {}, {term(Sort::kCar), term(Sort::kCar), term(Sort::kDist)});
      case 2: return node(Op::kOn, {}, {term(Sort::kCar), term(Sort::kLane)});
      case 3: return node(Op::kLeft, {}, {term(Sort::kLane), term(Sort::kLane)});
      case 4: return node(Op::kOccurs, {}, {term(Sort::kCar), term(Sort::kAction)});
      case 5: case 6: {
        const Sort s = static_cast<Sort>(pick(0, 3));
        Term a = term(s), b = term(s);
        // Two numbers would leave the sort open (lane or distance?): make one side a variable or
        // leftmost/rightmost.
        auto numeric = [](const Term& t) { return t.kind == Term::Kind::kLane || t.kind == Term::Kind::kDist; };
        if (numeric(a) && numeric(b)) {
          const std::vector<Variable> vs = visible_of(s);
          if (!vs.empty()) b = var_term(vs[pick(0, static_cast<int>(vs.size()) - 1)]);
          else if (s == Sort::kLane) b = Term{Term::Kind::kRightmost, Sort::kLane, "", 0};
          else return node(Op::kLe, {}, {a, b});
        }
        if (coin()) std::swap(a, b);
        return node(coin() ? Op::kEq : Op::kNeq, {}, {a, b});
      }
      default: {
        static constexpr Op kCmp[] = {Op::kLe, Op::kLt, Op::kGe, Op::kGt};
        return node(kCmp[pick(0, 3)], {}, {term(Sort::kDist), term(Sort::kDist)});
      }
    }
  }

  FormulaPtr gen(int depth) {
    if (depth <= 0 || coin(0.25)) return atom();
    const int k = pick(0, opt_.temporal ? 11 : 7);
    switch (k) {
      case 0: return node(Op::kNot, {gen(depth - 1)});
      case 1: return node(Op::kAnd, {gen(depth - 1), gen(depth - 1)});
      case 2: return node(Op::kOr, {gen(depth - 1), gen(depth - 1)});
      case 3: return node(Op::kImplies, {gen(depth - 1), gen(depth - 1)});
      case 4: return node(Op::kIff, {gen(depth - 1), gen(depth - 1)});
      case 5: case 6: case 7: return quantifier(depth);
      case 8: return node(Op::kNext, {gen(depth - 1)});
      case 9: return node(Op::kFinally, {gen(depth - 1)});
      case 10: return node(Op::kGlobally, {gen(depth - 1)});
      default: return node(Op::kUntil, {gen(depth - 1), gen(depth - 1)});
    }
  }

  FormulaPtr quantifier(int depth) {
    static const char* kNames[] = {"x", "y", "z", "l", "d", "a", "c1", "lane2"};
    auto f = std::make_shared<Formula>();
    f->op = coin() ? Op::kForall : Op::kExists;
    const int count = pick(1, 3);
    for (int i = 0; i < count; ++i) {
      std::string name = kNames[pick(0, 7)];
      bool dup = false;
      for (const Variable& v : f->vars) dup = dup || v.name == name;
      if (dup) continue;
      f->vars.push_back(Variable{name, static_cast<Sort>(pick(0, 3))});
    }
    const std::size_t mark = scope_.size();
    for (const Variable& v : f->vars) scope_.push_back(v);
    FormulaPtr body = gen(depth - 1);
    for (const Variable& v : f->vars) body = coin() ? node(Op::kAnd, {anchor(v), body}) : node(Op::kAnd, {body, anchor(v)});
    scope_.resize(mark);
    f->children.push_back(body);
    return f;
  }

  std::mt19937 rng_;
  Options opt_;
  std::vector<Variable> scope_;
};

/// A random scenario over the given cars: lanes uniform in 0..M-1, antisymmetric classes, random
/// actions (not necessarily a legal transition: the evaluator does not care).
inline Scenario random_scenario(std::mt19937& rng, int num_lanes, const std::vector<std::string>& cars, int steps) {
  Scenario sc;
  sc.num_lanes = num_lanes;
  sc.cars = cars;
  const std::size_t n = cars.size();
  std::uniform_int_distribution<int> lane(0, num_lanes - 1), cls(-2, 2), act(0, 4);
  for (int t = 0; t <= steps; ++t) {
    LogicalState s;
    s.lane.resize(n);
    s.dist.assign(n * n, 0);
    for (std::size_t i = 0; i < n; ++i) {
      s.lane[i] = lane(rng);
      for (std::size_t j = i + 1; j < n; ++j) s.set_d(i, j, cls(rng));
    }
    sc.states.push_back(s);
    if (t < steps) {
      std::vector<Action> a(n);
      for (auto& x : a) x = kAllActions[act(rng)];
      sc.actions.push_back(a);
    }
  }
  return sc;
}

}  // namespace lgl::htsl::test_util
