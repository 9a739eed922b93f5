#include "lgl/reasoning/asp_program.hpp"

#include <algorithm>
#include <map>
#include <set>

#include <fmt/format.h>

#include "lgl/util/error.hpp"

namespace lgl::reasoning {
namespace {

using htsl::Formula;
using htsl::Sort;
using htsl::Term;
using Op = Formula::Op;

// The action model, transitions and safety rules (spec "Actions and transitions", "Safety constraints").
constexpr const char* kBaseRules = R"(% ---- domains
lane(0..M-1) :- lanes(M).
other(C) :- car(C), C > 0.
cls(-2..2).
action(keep;inc_dist;dec_dist;cut_left;cut_right).
% eff(A,X): X = +1 the car moves forward relative to the others (dec_dist closes in), -1 back (inc_dist)
eff(keep,0). eff(inc_dist,-1). eff(dec_dist,1). eff(cut_left,0). eff(cut_right,0).
% ldelta(A,X): lane change of an action (lanes are numbered from the left)
ldelta(keep,0). ldelta(inc_dist,0). ldelta(dec_dist,0). ldelta(cut_left,-1). ldelta(cut_right,1).
sg(-2,-1). sg(-1,-1). sg(0,0). sg(1,1). sg(2,1).
% pairs of two cars that never do inc_dist/dec_dist keep their class: sd(I,J,D) (I < J), time-free
sdist(I,J,D) :- sd(I,J,D).
sdist(J,I,-D) :- sd(I,J,D).
sdist(C,C,0) :- car(C).
#show do/3. #show on/3. #show d/4. #show psat/2.
% goal_on is false only for the goal-free one-step enumeration (fallback and the S1 classes)
#external goal_on.
)";

constexpr const char* kStateRules = R"(% ---- snapshot t; query(t) is true while t is the horizon, then released (false). D(I,J) of a varying
% pair is d(I,J,D,t) with I < J (no view for the other orientation: rules match d/4 both ways)
#external query(t).
time(t).
% sign-order consistency: c1 strictly ahead of c2 (both not ego) => sign D(c1,ego) >= sign D(c2,ego);
% ahead(C1,C2): the fixed such pairs (transitively reduced); pairs with a moving other car use d/4
egosign(C,-S,t) :- d(0,C,E,t), sg(E,S).
:- ahead(C1,C2), egosign(C1,S1,t), egosign(C2,S2,t), S1 < S2.
:- d(I,J,D,t), I > 0, D >= 1, egosign(I,S1,t), egosign(J,S2,t), S1 < S2.
:- d(I,J,D,t), I > 0, D <= -1, egosign(J,S1,t), egosign(I,S2,t), S1 < S2.
)";

constexpr const char* kStepRules = R"(% ---- actions A_{t-1}: the ego chooses, other cars keep or follow their prediction
1 { do(0,A,t-1) : action(A) } 1.
do(C,A,t-1) :- pred(C,A,t-1).
do(C,keep,t-1) :- other(C), not haspred(C,t-1).
mv(C,t-1) :- do(C,A,t-1), eff(A,X), X != 0.
act(C,t-1) :- do(C,A,t-1), A != keep.
% ---- lanes
on(C,L+X,t) :- on(C,L,t-1), do(C,A,t-1), ldelta(A,X), lane(L+X).
:- on(C,L,t-1), do(C,A,t-1), ldelta(A,X), not lane(L+X).
% ---- distances d(I,J,D,t), I < J, D = D(I,J), only for pairs with a car that may do inc_dist/dec_dist.
% Pairs (ego, J) with J never moving (ef(J)): D(ego,J) moves by eff(A_ego) or stays; ch(J,t): it moves.
edir(X,t-1) :- do(0,A,t-1), eff(A,X), X != 0.
{ ch(J,t) } :- ef(J), mv(0,t-1).
:- ch(J,t), d(0,J,D,t-1), edir(X,t-1), not cls(D+X).
d(0,J,D+X,t) :- d(0,J,D,t-1), ch(J,t), edir(X,t-1), cls(D+X).
d(0,J,D,t) :- d(0,J,D,t-1), ef(J), not ch(J,t).
chg(0,t) :- ch(J,t).
% Other varying pairs gp(I,J): every class moves by at most one, in the direction of
% net = eff(A_I) - eff(A_J); a pair of two non-moving cars keeps its class; two cars moving the same way
% may change it by one either way
net(I,J,X-Y,t-1) :- gp(I,J), do(I,A,t-1), do(J,B,t-1), eff(A,X), eff(B,Y).
d(I,J,D,t) :- gp(I,J), d(I,J,D,t-1), not mv(I,t-1), not mv(J,t-1).
1 { d(I,J,E,t) : cls(E), D <= E, E <= D+1 } 1 :- gp(I,J), d(I,J,D,t-1), net(I,J,N,t-1), N > 0.
1 { d(I,J,E,t) : cls(E), D-1 <= E, E <= D } 1 :- gp(I,J), d(I,J,D,t-1), net(I,J,N,t-1), N < 0.
1 { d(I,J,E,t) : cls(E), D-1 <= E, E <= D+1 } 1 :- gp(I,J), d(I,J,D,t-1), net(I,J,0,t-1), mv(I,t-1), mv(J,t-1).
% inc_dist / dec_dist change at least one distance of the moving car
chg(I,t) :- gp(I,J), mv(I,t-1), d(I,J,D,t-1), not d(I,J,D,t).
chg(J,t) :- gp(I,J), mv(J,t-1), d(I,J,D,t-1), not d(I,J,D,t).
:- mv(C,t-1), not chg(C,t).
% ---- safety
% R0: the ego keeps the RSS distance to a car in front on its lane (D(C,ego) = -D(ego,C) = 1)
:- d(0,C,-1,t), on(0,L,t), on(C,L,t).
% C: no collision with the ego; other same-lane pairs only when one of them moved
:- d(0,C,0,t), on(0,L,t), on(C,L,t).
:- d(I,J,0,t), I > 0, on(I,L,t), on(J,L,t), act(I,t-1).
:- d(I,J,0,t), I > 0, on(I,L,t), on(J,L,t), act(J,t-1).
:- sd(I,J,0), on(I,L,t), on(J,L,t), act(I,t-1).
:- sd(I,J,0), on(I,L,t), on(J,L,t), act(J,t-1).
% R1: no dec_dist with a car in front on the same lane at class 0 or 1 (the mover's pairs all vary)
:- do(C2,dec_dist,t-1), on(C2,L,t-1), on(C1,L,t-1), C1 != C2, d(C1,C2,D,t-1), 0 <= D, D <= 1.
:- do(C2,dec_dist,t-1), on(C2,L,t-1), on(C1,L,t-1), C1 != C2, d(C2,C1,D,t-1), -1 <= D, D <= 0.
% R2, R3: no cut-in next to a car within class -1..1 on the target lane
:- do(C2,cut_left,t-1), on(C2,L,t-1), on(C1,L-1,t-1), C1 != C2, d(C1,C2,D,t-1), -1 <= D, D <= 1.
:- do(C2,cut_left,t-1), on(C2,L,t-1), on(C1,L-1,t-1), C1 != C2, d(C2,C1,D,t-1), -1 <= D, D <= 1.
:- do(C2,cut_left,t-1), on(C2,L,t-1), on(C1,L-1,t-1), C1 != C2, sdist(C1,C2,D), -1 <= D, D <= 1.
:- do(C2,cut_right,t-1), on(C2,L,t-1), on(C1,L+1,t-1), C1 != C2, d(C1,C2,D,t-1), -1 <= D, D <= 1.
:- do(C2,cut_right,t-1), on(C2,L,t-1), on(C1,L+1,t-1), C1 != C2, d(C2,C1,D,t-1), -1 <= D, D <= 1.
:- do(C2,cut_right,t-1), on(C2,L,t-1), on(C1,L+1,t-1), C1 != C2, sdist(C1,C2,D), -1 <= D, D <= 1.
)";

constexpr const char* kFirstRules = R"(% ---- projection onto the ego's first action and S1 (varying pairs only; the others are fixed)
#project do(0,A,0) : action(A).
#project on(C,L,1) : car(C), lane(L).
#project d(I,J,E,1) : d(I,J,E,1).
)";

constexpr const char* kCheckHeader = R"(% ---- horizon n (query(n) is declared in state(n))
)";

struct Var {
  int id = 0;
  Sort sort = Sort::kCar;
  bool operator<(const Var& o) const { return id < o.id; }
  bool operator==(const Var& o) const { return id == o.id; }
};

struct Node {
  std::string pred;
  std::vector<Var> free;  // sorted by id
};

std::string var_name(int id) { return fmt::format("V{}", id); }

const char* domain_pred(Sort s) {
  switch (s) {
    case Sort::kCar: return "car";
    case Sort::kLane: return "lane";
    case Sort::kDist: return "cls";
    case Sort::kAction: return "action";
  }
  return "car";
}

std::vector<Var> merge(std::vector<Var> a, const std::vector<Var>& b) {
  for (const Var& v : b)
    if (std::find(a.begin(), a.end(), v) == a.end()) a.push_back(v);
  std::sort(a.begin(), a.end());
  return a;
}

// Compiles HTSL formulas to rules of state(t): one predicate fK(Vars, t) per subformula, grounded once per
// step. What a formula at t needs from t+1 (X, F, G, U, and occurs, whose do/3 atoms at t are made by
// step(t+1)) goes through a placeholder xK(Vars, t): a free choice at t, fixed at the horizon by query(t)
// (false; true for G: the finite-trace end) and, once step t+1 exists, made equal to its target at t+1.
// This is Telingo's future-literal construction at the level of rules (reference/clingo.md §3, item 5).
class Compiler {
 public:
  Compiler(const htsl::Scenario& sc, std::string where) : sc_(sc), where_(std::move(where)) {}

  // Compiles a closed formula; returns its node.
  Node compile_closed(const Formula& f) {
    std::map<std::string, Var> env;
    Node n = compile(f, env);
    if (!n.free.empty()) throw InputError(fmt::format("{}: formula has free variables", where_));
    return n;
  }
  void set_where(std::string where) { where_ = std::move(where); }

  std::string state_rules, pos_rules;

  // Reference to a node's atom at time expression `time`.
  static std::string ref(const Node& n, const std::string& time) { return ref(n.pred, n.free, time); }
  static std::string ref(const std::string& pred, const std::vector<Var>& free, const std::string& time) {
    std::string s = pred + "(";
    for (const Var& v : free) s += var_name(v.id) + ",";
    return s + time + ")";
  }

 private:
  using Env = std::map<std::string, Var>;

  std::string term(const Term& t, const Env& env, Sort expected, std::vector<Var>& free) {
    switch (t.kind) {
      case Term::Kind::kVariable: {
        auto it = env.find(t.name);
        if (it == env.end()) throw InputError(fmt::format("{}: free variable '{}'", where_, t.name));
        if (it->second.sort != expected)
          throw InputError(fmt::format("{}: variable '{}' is a {} but used as a {}", where_, t.name,
                                       htsl::to_string(it->second.sort), htsl::to_string(expected)));
        free = merge(free, {it->second});
        return var_name(it->second.id);
      }
      case Term::Kind::kCar: {
        auto idx = sc_.car_index(t.name);
        if (!idx) throw InputError(fmt::format("{}: unknown car '{}'", where_, t.name));
        return std::to_string(*idx);
      }
      case Term::Kind::kLane: return std::to_string(t.value);
      case Term::Kind::kLeftmost: return "0";
      case Term::Kind::kRightmost: return std::to_string(sc_.num_lanes - 1);
      case Term::Kind::kDist: return std::to_string(t.value);
      case Term::Kind::kAction:
        if (!htsl::parse_action(t.name)) throw InputError(fmt::format("{}: unknown action '{}'", where_, t.name));
        return t.name;
    }
    return "0";
  }

  Sort term_sort(const Term& t, const Env& env) {
    switch (t.kind) {
      case Term::Kind::kVariable: {
        auto it = env.find(t.name);
        if (it == env.end()) throw InputError(fmt::format("{}: free variable '{}'", where_, t.name));
        return it->second.sort;
      }
      case Term::Kind::kCar: return Sort::kCar;
      case Term::Kind::kLane:
      case Term::Kind::kLeftmost:
      case Term::Kind::kRightmost: return Sort::kLane;
      case Term::Kind::kDist: return Sort::kDist;
      case Term::Kind::kAction: return Sort::kAction;
    }
    return Sort::kCar;
  }

  std::string fresh_pred() { return fmt::format("f{}", ++counter_); }

  static std::vector<std::string> domains(const std::vector<Var>& vars) {
    std::vector<std::string> out;
    for (const Var& v : vars) out.push_back(fmt::format("{}({})", domain_pred(v.sort), var_name(v.id)));
    return out;
  }

  void line(const std::string& head, std::vector<std::string> body, const std::vector<Var>& dom_vars) {
    for (auto& d : domains(dom_vars)) body.push_back(std::move(d));
    std::string rule = head;
    if (!body.empty()) rule += (head.empty() ? ":- " : " :- ") + fmt::format("{}", fmt::join(body, ", "));
    state_rules += rule + ".\n";
  }

  // Time-free over-approximation of a body literal (empty: dropped), for the possibility rules pK(Vars):
  // a binding of node K can be true at some step only if pK holds for it. Negations are dropped, lanes
  // and classes widen to every value a car or pair can take (don/2, ddist/3 in base).
  std::string pos_of(const std::string& lit) const {
    if (lit.rfind("not ", 0) == 0) return "";
    auto untimed = [](std::string s) {
      if (s.size() >= 3 && s.compare(s.size() - 3, 3, "(t)") == 0) return s.substr(0, s.size() - 3);
      if (s.size() >= 3 && s.compare(s.size() - 3, 3, ",t)") == 0) return s.substr(0, s.size() - 3) + ")";
      return s;
    };
    if (lit.rfind("d(", 0) == 0) return "ddist(" + untimed(lit).substr(2);
    if (lit.rfind("on(", 0) == 0) return "d" + untimed(lit);
    if (!lit.empty() && lit[0] == 'x') {
      const auto it = xpos_.find(lit.substr(0, lit.find('(')));
      return it == xpos_.end() ? "" : it->second;
    }
    if (!lit.empty() && lit[0] == 'f' && lit.find('(') != std::string::npos) return "p" + untimed(lit).substr(1);
    return lit;  // comparisons, sdist/3, domains
  }

  // Emits `n(Vars,t) :- body` with the domains of dom_vars, and its possibility rule into pos_rules.
  void emit(const Node& n, std::vector<std::string> body, const std::vector<Var>& dom_vars) {
    std::vector<std::string> pbody;
    for (const auto& l : body)
      if (std::string p = pos_of(l); !p.empty()) pbody.push_back(std::move(p));
    for (auto& d : domains(n.free)) pbody.push_back(std::move(d));
    std::string prule = "p" + ref(n, "t").substr(1);
    prule = prule.size() >= 3 && prule.compare(prule.size() - 3, 3, "(t)") == 0 ? prule.substr(0, prule.size() - 3)
                                                                                 : prule.substr(0, prule.size() - 3) + ")";
    if (!pbody.empty()) prule += fmt::format(" :- {}", fmt::join(pbody, ", "));
    pos_rules += prule + ".\n";
    line(ref(n, "t"), std::move(body), dom_vars);
  }

  // A placeholder x(Vars,t) for `target` at t+1 (target: an atom text over Vars at time "t", e.g. "f3(V1,t)"),
  // chosen only for bindings where the target is possible (`pos`: its possibility atom; empty: any binding).
  // Returns x's atom at t.
  std::string future(const Node& n, const std::string& target_at_t, bool value_at_end, const std::string& pos) {
    const std::string x = "x" + n.pred.substr(1);
    const std::string xt = ref(x, n.free, "t"), xp = ref(x, n.free, "t-1");
    xpos_[x] = pos;
    std::vector<std::string> dom;
    if (!pos.empty()) dom.push_back(pos);
    line("{ " + xt + " }", dom, n.free);
    if (value_at_end) {
      line("", pos.empty() ? std::vector<std::string>{"query(t)", "not " + xt}
                           : std::vector<std::string>{"query(t)", pos, "not " + xt}, n.free);
    } else {
      line("", {"query(t)", xt}, {});
    }
    line("", {xp, "not " + target_at_t}, {});
    line("", {target_at_t, "not " + xp, "t > 0"}, {});
    return xt;
  }

  Node compile(const Formula& f, const Env& env) {
    Node n;
    n.pred = fresh_pred();
    auto args_of = [&](std::initializer_list<Sort> sorts) {
      std::vector<std::string> args;
      std::size_t k = 0;
      for (Sort s : sorts) args.push_back(term(f.terms.at(k++), env, s, n.free));
      return args;
    };
    switch (f.op) {
      case Op::kTrue: emit(n, {}, {}); return n;
      case Op::kFalse: state_rules += fmt::format("% {}(t) is false\n", n.pred); return n;
      case Op::kDist: {
        const auto a = args_of({Sort::kCar, Sort::kCar, Sort::kDist});
        // d/4 holds each varying pair once (I < J): match it in both orientations
        emit(n, {fmt::format("d({},{},{},t)", a[0], a[1], a[2])}, n.free);
        emit(n, {fmt::format("d({},{},DE,t)", a[1], a[0]), fmt::format("{} = -DE", a[2])}, n.free);
        emit(n, {fmt::format("sdist({})", fmt::join(a, ","))}, n.free);  // pairs that never change
        return n;
      }
      case Op::kOn: {
        const auto a = args_of({Sort::kCar, Sort::kLane});
        emit(n, {fmt::format("on({},t)", fmt::join(a, ","))}, n.free);
        return n;
      }
      case Op::kOccurs: {
        // do(C,A,t) is made by step(t+1): false at the horizon, else equal to do(C,A,t) (checked at t+1,
        // where the placeholder's t-1 is this t).
        const auto a = args_of({Sort::kCar, Sort::kAction});
        const std::string x = future(n, fmt::format("do({},t-1)", fmt::join(a, ",")), false, "");
        // future() linked x(t-1) with its target written at t-1 already; the node is x at t.
        emit(n, {x}, {});
        return n;
      }
      case Op::kLeft: {
        const std::string a = term(f.terms.at(0), env, Sort::kLane, n.free);
        const std::string b = term(f.terms.at(1), env, Sort::kLane, n.free);
        emit(n, {fmt::format("{}+1 == {}", a, b)}, n.free);
        return n;
      }
      case Op::kEq: case Op::kNeq: case Op::kLe: case Op::kLt: case Op::kGe: case Op::kGt: {
        Sort s = Sort::kDist;
        if (f.op == Op::kEq || f.op == Op::kNeq) {
          s = term_sort(f.terms.at(0), env);
          if (f.terms.at(0).kind != Term::Kind::kVariable && f.terms.at(1).kind == Term::Kind::kVariable)
            s = term_sort(f.terms.at(1), env);
        }
        const std::string a = term(f.terms.at(0), env, s, n.free);
        const std::string b = term(f.terms.at(1), env, s, n.free);
        const char* cmp = f.op == Op::kEq ? "==" : f.op == Op::kNeq ? "!=" : f.op == Op::kLe ? "<=" : f.op == Op::kLt ? "<"
                        : f.op == Op::kGe ? ">=" : ">";
        emit(n, {fmt::format("{} {} {}", a, cmp, b)}, n.free);
        return n;
      }
      default: break;
    }
    // Composite nodes.
    std::vector<Node> ch;
    if (f.op == Op::kForall || f.op == Op::kExists) {
      Env inner = env;
      std::vector<Var> bound;
      for (const auto& v : f.vars) {
        Var var{++var_counter_, v.sort};
        inner[v.name] = var;
        bound.push_back(var);
      }
      Node c = compile(*f.children.at(0), inner);
      for (const Var& v : c.free)
        if (std::find(bound.begin(), bound.end(), v) == bound.end()) n.free.push_back(v);
      if (f.op == Op::kExists) {
        emit(n, {ref(c, "t")}, n.free);
      } else {
        Node neg = n;  // counterexample exists: some binding of the bound vars makes the body false
        neg.pred = n.pred + "n";
        std::vector<Var> dom = merge(c.free, n.free);  // neg's head has n's free variables only
        emit(neg, {"not " + ref(c, "t")}, dom);
        emit(n, {"not " + ref(neg, "t")}, n.free);
      }
      return n;
    }
    for (const auto& c : f.children) ch.push_back(compile(*c, env));
    for (const Node& c : ch) n.free = merge(n.free, c.free);
    switch (f.op) {
      case Op::kNot: emit(n, {"not " + ref(ch.at(0), "t")}, n.free); break;
      case Op::kAnd: emit(n, {ref(ch.at(0), "t"), ref(ch.at(1), "t")}, n.free); break;
      case Op::kOr:
        emit(n, {ref(ch.at(0), "t")}, n.free);
        emit(n, {ref(ch.at(1), "t")}, n.free);
        break;
      case Op::kImplies:
        emit(n, {"not " + ref(ch.at(0), "t")}, n.free);
        emit(n, {ref(ch.at(1), "t")}, n.free);
        break;
      case Op::kIff:
        emit(n, {ref(ch.at(0), "t"), ref(ch.at(1), "t")}, n.free);
        emit(n, {"not " + ref(ch.at(0), "t"), "not " + ref(ch.at(1), "t")}, n.free);
        break;
      case Op::kNext: {  // X phi: phi at t+1; false at the last step
        const std::string x = future(n, ref(ch.at(0), "t"), false, pos_of(ref(ch.at(0), "t")));
        emit(n, {x}, {});
        break;
      }
      case Op::kFinally: {  // F phi = phi | X F phi
        const std::string x = future(n, ref(n, "t"), false, pos_of(ref(n, "t")));
        emit(n, {ref(ch.at(0), "t")}, n.free);
        emit(n, {x}, {});
        break;
      }
      case Op::kGlobally: {  // G phi = phi & (last step | X G phi)
        const std::string x = future(n, ref(n, "t"), true, pos_of(ref(ch.at(0), "t")));
        emit(n, {ref(ch.at(0), "t"), x}, {});
        break;
      }
      case Op::kUntil: {  // a U b = b | (a & X (a U b))
        const std::string x = future(n, ref(n, "t"), false, pos_of(ref(n, "t")));
        emit(n, {ref(ch.at(1), "t")}, n.free);
        emit(n, {ref(ch.at(0), "t"), x}, {});
        break;
      }
      default: throw InputError(fmt::format("{}: unsupported formula node", where_));
    }
    return n;
  }

  std::map<std::string, std::string> xpos_;  // placeholder predicate -> possibility atom of its target
  const htsl::Scenario& sc_;
  std::string where_;
  int counter_ = 0;
  int var_counter_ = 0;
};

}  // namespace

std::string AspProgram::full_text() const {
  return "#program base.\n" + base + "\n#program state(t).\n" + state + "\n#program step(t).\n" + step +
         "\n#program first.\n" + first + "\n#program check(n).\n" + check;
}

AspProgram compile_program(const ReasoningProblem& problem, const htsl::Formula& goal) {
  const htsl::Scenario& sc = problem.snapshot;
  const htsl::LogicalState& s0 = sc.states.at(0);
  const std::size_t n = sc.cars.size();
  AspProgram p;
  std::string& b = p.base;
  b += "% ---- snapshot S0; car numbers:";
  for (std::size_t i = 0; i < n; ++i) b += fmt::format(" {}={}", i, sc.cars[i]);
  b += fmt::format("\nlanes({}).\ncar(0..{}).\n", sc.num_lanes, n - 1);
  for (std::size_t i = 0; i < n; ++i) b += fmt::format("on({},{},0). ", i, s0.lane[i]);
  b += "\n";
  // Cars whose distances may change: the ego and other cars with a predicted inc_dist/dec_dist. A pair
  // of two others cars that never do either keeps its class (spec: "a pair of two cars that both do keep
  // or cuts keeps its class"), so it is a time-free fact sd/3 instead of per-step atoms and rules.
  p.moves.assign(n, 0);
  p.moves[0] = 1;
  for (const auto& [car, acts] : problem.predictions) {
    const auto idx = sc.car_index(car);
    if (!idx) throw InputError(fmt::format("prediction: unknown car '{}'", car));
    for (htsl::Action a : acts)
      if (a == htsl::Action::kIncDist || a == htsl::Action::kDecDist) p.moves[*idx] = 1;
  }
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j) {
      if (!p.moves[i] && !p.moves[j]) {
        b += fmt::format("sd({},{},{}). ", i, j, s0.d(i, j));
      } else {
        b += fmt::format("d({},{},{},0). ", i, j, s0.d(i, j));
        b += i == 0 && !p.moves[j] ? fmt::format("ef({}). ", j) : fmt::format("gp({},{}). ", i, j);
      }
    }
  b += "\n";
  // Fixed ordered pairs for the sign-order rule: ahead(a,b) iff D(a,b) >= 1, both fixed other cars. If the
  // relation is acyclic (always for real geometry) a pair implied by a chain a -> c -> b is dropped.
  {
    std::vector<std::vector<char>> ahead(n, std::vector<char>(n, 0)), reach;
    for (std::size_t i = 1; i < n; ++i)
      for (std::size_t j = 1; j < n; ++j)
        ahead[i][j] = i != j && !p.moves[i] && !p.moves[j] && s0.d(i, j) >= 1;
    reach = ahead;
    for (std::size_t k = 1; k < n; ++k)
      for (std::size_t i = 1; i < n; ++i)
        for (std::size_t j = 1; j < n; ++j)
          if (reach[i][k] && reach[k][j]) reach[i][j] = 1;
    bool acyclic = true;
    for (std::size_t i = 1; i < n; ++i) acyclic = acyclic && !reach[i][i];
    for (std::size_t i = 1; i < n; ++i)
      for (std::size_t j = 1; j < n; ++j) {
        if (!ahead[i][j]) continue;
        bool implied = false;
        for (std::size_t k = 1; acyclic && k < n && !implied; ++k) implied = k != i && k != j && ahead[i][k] && ahead[k][j];
        if (!implied) b += fmt::format("ahead({},{}). ", i, j);
      }
    b += "\n";
  }
  b += "lanemover(0). ";  // cars that may change lanes: the ego and predicted cutters
  for (const auto& [car, acts] : problem.predictions) {
    const auto idx = sc.car_index(car);
    for (htsl::Action a : acts)
      if (a == htsl::Action::kCutLeft || a == htsl::Action::kCutRight) {
        b += fmt::format("lanemover({}). ", *idx);
        break;
      }
  }
  b += "\n";
  for (const auto& [car, acts] : problem.predictions) {
    const auto idx = sc.car_index(car);
    for (std::size_t t = 0; t < acts.size(); ++t)
      b += fmt::format("pred({},{},{}). haspred({},{}). ", *idx, htsl::to_string(acts[t]), t, *idx, t);
    b += "\n";
  }
  b += kBaseRules;

  Compiler comp(sc, "goal");
  p.state = kStateRules;
  p.state += "% ---- HTSL formulas at t\n";
  p.check = kCheckHeader;
  // Goal F phi: phi at the horizon n, and at no step 1..n-1 (those have query false).
  const Node g = comp.compile_closed(*goal.children.at(0));
  std::string goal_rules = "% ---- goal F phi\n";
  goal_rules += fmt::format(":- query(n), goal_on, not {}.\n:- {}, goal_on, not query(n).\n", Compiler::ref(g, "n"),
                            Compiler::ref(g, "n"));
  std::string pref_rules = "% ---- preferences: psat(K,n) iff preference K holds at step 0 of this scenario\n";
  for (std::size_t k = 0; k < problem.preferences.size(); ++k) {
    const auto& pref = problem.preferences[k];
    if (!pref.formula) throw InputError(fmt::format("preferences[{}]: no formula", k));
    comp.set_where(pref.source.empty() ? fmt::format("preferences[{}]", k) : pref.source);
    const Node pn = comp.compile_closed(*pref.formula);
    pref_rules += fmt::format("psat({},n) :- query(n), {}.\n#project psat({},n).\n", k, Compiler::ref(pn, "0"), k);
    p.pref_utility.push_back(pref.utility);
  }
  p.state += comp.state_rules;
  p.base += "% ---- where HTSL subformulas can possibly hold (time-free over-approximation)\n";
  p.base += "don(C,L) :- on(C,L,0).\ndon(C,L) :- lanemover(C), lane(L).\n";
  p.base += "ddist(I,J,D) :- sdist(I,J,D).\nddist(I,J,D) :- d(I,J,_,0), cls(D).\nddist(J,I,D) :- d(I,J,_,0), cls(D).\n";
  p.base += comp.pos_rules;
  p.check += goal_rules + pref_rules;
  p.step = kStepRules;
  p.first = kFirstRules;
  return p;
}

}  // namespace lgl::reasoning
