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
// The program is generic in S0: the snapshot enters through the externals on0/2, d0/3 and sd/3, so one
// grounding serves every snapshot of the same shape (cars, lanes, horizon, formulas, predictions). All
// steps 1..H are grounded at once; the scenario length is the choice end(n), and steps after n are dead
// (live/1 false), so nothing is derived there.
constexpr const char* kBaseRules = R"(% ---- domains
lane(0..M-1) :- lanes(M).
time(0..H) :- horizon(H).
other(C) :- car(C), C > 0.
cls(-2..2).
action(keep;inc_dist;dec_dist;cut_left;cut_right).
% eff(A,X): X = +1 the car moves forward relative to the others (dec_dist closes in), -1 back (inc_dist)
eff(keep,0). eff(inc_dist,-1). eff(dec_dist,1). eff(cut_left,0). eff(cut_right,0).
% ldelta(A,X): lane change of an action (lanes are numbered from the left)
ldelta(keep,0). ldelta(inc_dist,0). ldelta(dec_dist,0). ldelta(cut_left,-1). ldelta(cut_right,1).
sg(-2,-1). sg(-1,-1). sg(0,0). sg(1,1). sg(2,1).
% ---- the snapshot S0, set per call: lanes on0(C,L); classes d0(I,J,D) of varying pairs vp(I,J) (a car
% that may do inc_dist/dec_dist: the ego, predicted movers); sd(I,J,D) of fixed pairs fp(I,J) (both never
% move: their class never changes, spec "a pair of two cars that both do keep or cuts keeps its class")
#external on0(C,L) : car(C), lane(L).
#external d0(I,J,D) : vp(I,J), cls(D).
#external sd(I,J,D) : fp(I,J), cls(D).
vp(0,J) :- ef(J).
vp(I,J) :- gp(I,J).
on(C,L,0) :- on0(C,L).
d(I,J,D,0) :- d0(I,J,D).
sdist(I,J,D) :- sd(I,J,D).
sdist(J,I,-D) :- sd(I,J,D).
sdist(C,C,0) :- car(C).
% c1 strictly ahead of c2 (a fixed pair), for the sign-order rule
ahead(I,J) :- sd(I,J,D), D >= 1.
ahead(J,I) :- sd(I,J,D), D <= -1.
snear(I,J) :- sdist(I,J,D), I != J, -1 <= D, D <= 1.
% ---- the scenario length n = end(n); query(t): t is the last step; live(t): t <= n
1 { end(T) : time(T), T > 0 } 1.
query(T) :- end(T).
live(T) :- time(T), end(E), T <= E.
% goal_on is false only for the goal-free one-step successors (the fallback)
#external goal_on.
#show do/3. #show on/3. #show d/4. #show psat/1. #show end/1.
)";

// The search order (clasp's domain heuristic, `--heuristic=Domain`). Every atom that a scenario is made of
// gets a level of its own (the solver decides atoms of a higher level first) and a sign (true first):
// the length, shortest first; the preferences that earn utility; the ego's actions in time order (per
// step dec_dist, cut_left, cut_right, inc_dist, keep); the class changes ch(J,t) of the (ego, J) pairs in
// time and car order; the classes of other varying pairs (predictions only) in time and pair order,
// lowest first. With a static order and fixed signs, the first model a CDCL solver finds in a space is its
// least in that order (a flipped decision is implied by the decisions before it, and learnt clauses by the
// program), so the witness of a class, the first model that attains its best, is the least of its equally
// good scenarios whatever the solver learnt in earlier calls: the spec's "first in a fixed deterministic
// order" (docs/reasoning.md, "Witness order"). `plan` false leaves the actions and classes to clasp's
// activity-based choice: with preferences that is faster and the witness depends on the call history.
// Levels are numbered densely and must stay within clasp's kMaxHeuristicLevel (it clamps larger ones, and a
// length that is no longer decided first breaks the early stop): the groups that would not fit, first the
// predicted pairs' classes and then the class changes, are left to clasp (AspProgram::fixed_order_complete).
void add_search_order(AspProgram& p, int cars, int horizon,
                      const std::vector<std::pair<int, int>>& predicted_pairs,
                      const std::vector<std::size_t>& positive_preferences, bool plan) {
  const long long n = cars, h = horizon, pairs = static_cast<long long>(predicted_pairs.size());
  const long long k = static_cast<long long>(positive_preferences.size());
  const long long pair_width = 5 * h * pairs + 1, change_width = h * n + 1, action_width = 5 * h + 1;
  const long long top_width = (plan ? k : 1) + 1 + h + 1;  // preferences, length
  bool rank_pairs = plan && pairs > 0, rank_changes = plan;
  if (rank_pairs && 1 + pair_width + change_width + action_width + top_width > kMaxHeuristicLevel) rank_pairs = false;
  if (rank_changes && 1 + change_width + action_width + top_width > kMaxHeuristicLevel) rank_changes = false;
  std::string& out = p.base;
  out += "% ---- search order: length, preferences, the ego's actions, the classes (levels: higher first)\n";
  long long base = 1;  // lowest level of the next group; level 0 is clasp's own choice
  if (rank_pairs) {
    for (std::size_t q = 0; q < predicted_pairs.size(); ++q)
      out += fmt::format("pairrank({},{},{}). ", predicted_pairs[q].first, predicted_pairs[q].second,
                         pairs - 1 - static_cast<long long>(q));
    out += fmt::format(
        "\n#heuristic d(I,J,E,T) : pairrank(I,J,Q), cls(E), time(T), T > 0. [{} + (({}-T)*{} + Q)*5 + 2-E, true]\n",
        base, h, pairs);
    base += pair_width;
  }
  if (rank_changes) {
    out += fmt::format("#heuristic ch(J,T) : ef(J), time(T), T > 0. [{} + ({}-T)*{} + {}-J, true]\n", base, h, n, n);
    base += change_width;
  }
  if (plan) {
    out += "arank(dec_dist,0). arank(cut_left,1). arank(cut_right,2). arank(inc_dist,3). arank(keep,4).\n";
    out += fmt::format("#heuristic do(0,A,T) : arank(A,R), time(T), T < {}. [{} + ({}-T)*5 + 4-R, true]\n", h, base,
                       h - 1);
    base += action_width;
    // Only the preferences that earn utility: also deciding the penalising ones first (false) costs more
    // conflicts on the benchmark than it saves.
    for (std::size_t q = 0; q < positive_preferences.size(); ++q)
      out += fmt::format("#heuristic psat({}). [{}, true]\n", positive_preferences[q],
                         base + k - static_cast<long long>(q));
    base += k + 1;
  } else {  // one level, clasp picks among them by activity (a level per preference, a patch not kept:
            // the benchmark's Pf1..Pf5 conflicts_total 68,324 -> 72,226)
    out += fmt::format("#heuristic psat(K) : putil(K,U), U > 0. [{}, true]\n", base);
    base += 1;
  }
  out += fmt::format("#heuristic end(T) : time(T), T > 0. [{} + {}-T, true]\n", base, h + 1);
  p.top_level = base + h;
  p.fixed_order_complete = plan && rank_changes && (rank_pairs || pairs == 0);
  // The groups above fit by construction (h <= kMaxHorizon, at most 999 positive preferences: each adds a
  // distinct utility sum, see kMaxPreferenceLevels).
  if (p.top_level > kMaxHeuristicLevel)
    throw InputError(fmt::format("the search order needs heuristic level {}, above clasp's {}", p.top_level,
                                 kMaxHeuristicLevel));
}

// Symmetry breaking without predictions: a scenario with a keep after step 0, or with a cut that the next step
// undoes (after step 0), repeats a snapshot, and dropping the repeat gives a shorter scenario with the same A0
// and S1, as safe and as goal-reaching. When shorter is better (shortest_best, set per call: w1 >= 0) such
// scenarios never decide the answer, so they need not be searched. The keep rule also holds with preferences
// that cannot tell a repeated snapshot from one (no X, no occurs: stutter-invariant); the cut rules only
// without preferences (an undone cut's middle snapshot may be what a preference sees).
constexpr const char* kNoKeepAfterStepZero = R"(% ---- no predictions, no preference that sees a repeated snapshot: no keep after step 0
#external shortest_best.
:- do(0,keep,T), T >= 1, shortest_best.
)";
constexpr const char* kNoUndoneCut = R"(% ---- no preferences either: no cut undone by the next step after step 0
:- do(0,cut_left,T-1), do(0,cut_right,T), T >= 2, shortest_best.
:- do(0,cut_right,T-1), do(0,cut_left,T), T >= 2, shortest_best.
)";

bool stutter_invariant(const htsl::Formula& f) {
  if (f.op == htsl::Formula::Op::kNext || f.op == htsl::Formula::Op::kOccurs) return false;
  return std::all_of(f.children.begin(), f.children.end(), [](const auto& c) { return stutter_invariant(*c); });
}
// A preference without a formula is not (compile_program refuses it later, with its name).
bool stutter_invariant(const std::vector<htsl::Preference>& preferences) {
  return std::all_of(preferences.begin(), preferences.end(),
                     [](const htsl::Preference& pf) { return pf.formula && stutter_invariant(*pf.formula); });
}

constexpr const char* kStateRules = R"(% ---- snapshot t (0..H). D(I,J) of a varying pair is d(I,J,D,t) with I < J (no view for the other
% orientation: rules match d/4 both ways)
% sign-order consistency: c1 strictly ahead of c2 (both not ego) => sign D(c1,ego) >= sign D(c2,ego)
egosign(C,-S,t) :- d(0,C,E,t), sg(E,S).
% a car that never changes lanes (lanefix/1) is on its S0 lane at every step: one atom for all steps
on(C,L,t) :- on0(C,L), lanefix(C).
% redundant (one lane per car follows from the transitions) but it lets propagation see it at once, e.g.
% that a scenario cannot end both on the leftmost and on the rightmost lane
:- on(C,L1,t), on(C,L2,t), L1 < L2, not lanefix(C).
% for R1-R3: close(C1,C2,t): D(C1,C2) in {0,1}; near(C1,C2,t): D(C1,C2) in -1..1 (varying pairs)
close(I,J,t) :- d(I,J,D,t), 0 <= D, D <= 1.
close(J,I,t) :- d(I,J,D,t), -1 <= D, D <= 0.
near(I,J,t) :- d(I,J,D,t), -1 <= D, D <= 1.
near(J,I,t) :- d(I,J,D,t), -1 <= D, D <= 1.
:- ahead(C1,C2), egosign(C1,S1,t), egosign(C2,S2,t), S1 < S2.
:- d(I,J,D,t), I > 0, D >= 1, egosign(I,S1,t), egosign(J,S2,t), S1 < S2.
:- d(I,J,D,t), I > 0, D <= -1, egosign(J,S1,t), egosign(I,S2,t), S1 < S2.
)";

constexpr const char* kStepRules = R"(% ---- step t (1..H), dead unless live(t). Actions A_{t-1}: the ego chooses, others keep or follow their prediction
1 { do(0,A,t-1) : action(A) } 1 :- live(t).
do(C,A,t-1) :- pred(C,A,t-1), live(t).
do(C,keep,t-1) :- other(C), not haspred(C,t-1), live(t).
mv(C,t-1) :- do(C,A,t-1), eff(A,X), X != 0.
act(C,t-1) :- do(C,A,t-1), A != keep.
% ---- lanes
on(C,L+X,t) :- on(C,L,t-1), do(C,A,t-1), ldelta(A,X), lane(L+X), not lanefix(C).
:- on(C,L,t-1), do(C,A,t-1), ldelta(A,X), not lane(L+X), not lanefix(C).
% ---- distances d(I,J,D,t), I < J, D = D(I,J), only for pairs with a car that may do inc_dist/dec_dist.
% Pairs (ego, J) with J never moving (ef(J)): D(ego,J) moves by eff(A_ego) or stays; ch(J,t): it moves.
edir(X,t-1) :- do(0,A,t-1), eff(A,X), X != 0.
{ ch(J,t) } :- ef(J), mv(0,t-1).
:- ch(J,t), d(0,J,D,t-1), edir(X,t-1), not cls(D+X).
d(0,J,D+X,t) :- d(0,J,D,t-1), ch(J,t), edir(X,t-1), cls(D+X).
d(0,J,D,t) :- d(0,J,D,t-1), ef(J), not ch(J,t), live(t).
chg(0,t) :- ch(J,t).
% Other varying pairs gp(I,J): every class moves by at most one, in the direction of
% net = eff(A_I) - eff(A_J); a pair of two non-moving cars keeps its class; two cars moving the same way
% may change it by one either way
net(I,J,X-Y,t-1) :- gp(I,J), do(I,A,t-1), do(J,B,t-1), eff(A,X), eff(B,Y).
d(I,J,D,t) :- gp(I,J), d(I,J,D,t-1), not mv(I,t-1), not mv(J,t-1), live(t).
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
:- do(C2,dec_dist,t-1), on(C2,L,t-1), on(C1,L,t-1), C1 != C2, close(C1,C2,t-1).
% R2, R3: no cut-in next to a car within class -1..1 on the target lane
:- do(C2,cut_left,t-1), on(C2,L,t-1), on(C1,L-1,t-1), near(C1,C2,t-1).
:- do(C2,cut_left,t-1), on(C2,L,t-1), on(C1,L-1,t-1), snear(C1,C2).
:- do(C2,cut_right,t-1), on(C2,L,t-1), on(C1,L+1,t-1), near(C1,C2,t-1).
:- do(C2,cut_right,t-1), on(C2,L,t-1), on(C1,L+1,t-1), snear(C1,C2).
)";

// Preference utility levels: pu(V) iff the satisfied preferences sum to V; ok(N,V): length N and level V.
// The reasoner prunes with clauses over ok/2 (see reasoner.cpp).
constexpr const char* kCheckRules = R"(% ---- preference utility of the scenario
pu(V) :- V = #sum { U,K : psat(K), putil(K,U) }.
:- 2 #count { V : pu(V) }.  % redundant, as above (pairs of levels grounded quadratically in their number)
ok(N,V) :- end(N), pu(V).
)";

struct Var {
  int id = 0;
  Sort sort = Sort::kCar;
  bool operator<(const Var& o) const { return id < o.id; }
  bool operator==(const Var& o) const { return id == o.id; }
};

// A compiled subformula: either a predicate pred(free..., t) defined by rules, or inline: a conjunction of
// body literals (time written as $T) that needs no atom of its own. Atoms, comparisons and conjunctions stay
// inline, which keeps the ground program small (no atom per conjunct and binding).
struct Node {
  std::string pred;             // named node
  std::vector<Var> free;        // sorted by id
  bool inl = false;             // inline node: `lits`, with the variables of each in `lit_vars`
  std::vector<std::string> lits;
  std::vector<std::vector<Var>> lit_vars;
  std::string neg;              // inline single literal: its negation as one literal (else empty)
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

// Compiles HTSL formulas to rules of state(t): a predicate fK(Vars, t) per subformula that needs one
// (disjunctions, quantifiers, temporal operators, dist/3), inline body literals for the rest. Temporal
// operators refer to t+1 directly: all steps are grounded at once, and live(t+1) is false at the last step.
class Compiler {
 public:
  Compiler(const htsl::Scenario& sc, std::string where) : sc_(sc), where_(std::move(where)) {}

  // Compiles a closed formula; returns its node. Records its rules' instances per step (per_formula).
  Node compile_closed(const Formula& f) {
    std::map<std::string, Var> env;
    const double before = rule_instances_;
    Node n = compile(f, env);
    if (!n.free.empty()) throw InputError(fmt::format("{}: formula has free variables", where_));
    per_formula.emplace_back(where_, rule_instances_ - before);
    return n;
  }
  // The formulas compiled so far, with the instances per step of their rules (an upper bound on what the
  // grounder instantiates: the product of each rule's variable domains, summed over the rules).
  std::vector<std::pair<std::string, double>> per_formula;
  double rule_instances() const { return rule_instances_; }
  void set_where(std::string where) { where_ = std::move(where); }

  // The node as one atom (defining it by a rule if it is inline).
  Node named(const Node& n) {
    if (!n.inl) return n;
    Node out;
    out.pred = fresh_pred();
    out.free = n.free;
    line(ref(out, "t"), lits_at(n, "t"), n.free);
    return out;
  }
  // The node's body literals at time expression `time`.
  static std::vector<std::string> lits_at(const Node& n, const std::string& time) {
    if (!n.inl) return {ref(n, time)};
    std::vector<std::string> out;
    for (const std::string& l : n.lits) {
      std::string lit;
      std::size_t pos = 0;
      for (std::size_t k = l.find("$T"); k != std::string::npos; pos = k + 2, k = l.find("$T", pos)) {
        lit.append(l, pos, k - pos);
        lit += time;
      }
      lit.append(l, pos, std::string::npos);
      out.push_back(std::move(lit));
    }
    return out;
  }

  std::string state_rules;
  std::string last_rules;  // time-free rules (rules of the check part)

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

  // The combinations of `vars` over their domains: the instances of a rule over them.
  double combinations(const std::vector<Var>& vars) const {
    double n = 1.0;
    for (const Var& v : vars)
      n *= v.sort == Sort::kCar ? static_cast<double>(sc_.cars.size()) : v.sort == Sort::kLane ? sc_.num_lanes : 5.0;
    return n;
  }

  void line(const std::string& head, std::vector<std::string> body, const std::vector<Var>& dom_vars) {
    rule_instances_ += combinations(dom_vars);
    for (auto& d : domains(dom_vars)) body.push_back(std::move(d));
    std::string rule = head;
    if (!body.empty()) rule += (head.empty() ? ":- " : " :- ") + fmt::format("{}", fmt::join(body, ", "));
    state_rules += rule + ".\n";
  }

  // The negation of a node as body literals at $T.
  std::vector<std::string> negated(const Node& c) {
    if (c.inl && !c.neg.empty()) return {c.neg};
    return {"not " + ref(named(c), "$T")};
  }
  static Node inline_node(std::vector<Var> free, std::vector<std::string> lits, std::string neg = "") {
    Node n;
    n.inl = true;
    n.free = std::move(free);
    n.lits = std::move(lits);
    n.lit_vars.assign(n.lits.size(), n.free);
    n.neg = std::move(neg);
    return n;
  }
  // `exists bound: body` with the body a conjunction: each bound variable is pushed into the smallest group
  // of conjuncts that mention it (miniscoping: exists v: A & B(v) == A & exists v: B(v)), so that the
  // rules range over the variables of one group, not over the product of all bound variables.
  Node exists_node(Node n, const Node& body, const std::vector<Var>& bound) {
    std::vector<std::string> lits = body.inl ? body.lits : std::vector<std::string>{ref(body, "$T")};
    std::vector<std::vector<Var>> vars = body.inl ? body.lit_vars : std::vector<std::vector<Var>>{body.free};
    auto mentions = [&](std::size_t k, const Var& v) { return std::find(vars[k].begin(), vars[k].end(), v) != vars[k].end(); };
    std::vector<Var> order = bound;
    auto count = [&](const Var& v) {
      std::size_t c = 0;
      for (std::size_t k = 0; k < lits.size(); ++k) c += mentions(k, v);
      return c;
    };
    std::stable_sort(order.begin(), order.end(), [&](const Var& a, const Var& b) { return count(a) < count(b); });
    for (const Var& v : order) {
      std::vector<std::size_t> group;
      for (std::size_t k = 0; k < lits.size(); ++k)
        if (mentions(k, v)) group.push_back(k);
      if (group.empty() || group.size() == lits.size()) continue;
      Node e;
      e.pred = fresh_pred();
      std::vector<Var> all;
      std::vector<std::string> glits;
      for (std::size_t k : group) {
        all = merge(all, vars[k]);
        glits.push_back(lits[k]);
      }
      for (const Var& w : all)
        if (!(w == v)) e.free.push_back(w);
      line(ref(e, "t"), lits_at(inline_node({}, glits), "t"), all);
      std::vector<std::string> rest_lits{ref(e, "$T")};
      std::vector<std::vector<Var>> rest_vars{e.free};
      for (std::size_t k = 0; k < lits.size(); ++k)
        if (!mentions(k, v)) {
          rest_lits.push_back(lits[k]);
          rest_vars.push_back(vars[k]);
        }
      lits = std::move(rest_lits);
      vars = std::move(rest_vars);
    }
    std::vector<Var> all;
    for (const auto& vs : vars) all = merge(all, vs);
    line(ref(n, "t"), lits_at(inline_node({}, lits), "t"), all);
    return n;
  }
  static std::vector<std::string> at_t(const std::vector<std::string>& lits) {
    Node tmp = inline_node({}, lits);
    return lits_at(tmp, "t");
  }
  static std::vector<std::string> cat(std::vector<std::string> a, const std::vector<std::string>& b) {
    a.insert(a.end(), b.begin(), b.end());
    return a;
  }

  Node compile(const Formula& f, const Env& env) {
    std::vector<Var> free;
    auto args_of = [&](std::initializer_list<Sort> sorts) {
      std::vector<std::string> args;
      std::size_t k = 0;
      for (Sort s : sorts) args.push_back(term(f.terms.at(k++), env, s, free));
      return args;
    };
    Node n;
    n.pred = fresh_pred();
    switch (f.op) {
      case Op::kTrue: return inline_node({}, {});
      case Op::kFalse: state_rules += fmt::format("% {}(t) is false\n", n.pred); return n;
      case Op::kDist: {
        const auto a = args_of({Sort::kCar, Sort::kCar, Sort::kDist});
        n.free = free;
        // d/4 holds each varying pair once (I < J): match it in both orientations
        line(ref(n, "t"), {fmt::format("d({},{},{},t)", a[0], a[1], a[2])}, n.free);
        line(ref(n, "t"), {fmt::format("d({},{},DE,t)", a[1], a[0]), fmt::format("{} = -DE", a[2])}, n.free);
        line(ref(n, "t"), {fmt::format("sdist({})", fmt::join(a, ","))}, n.free);  // pairs that never change
        return n;
      }
      case Op::kOn: {
        const auto a = args_of({Sort::kCar, Sort::kLane});
        const std::string atom = fmt::format("on({},$T)", fmt::join(a, ","));
        return inline_node(free, {atom}, "not " + atom);
      }
      case Op::kOccurs: {
        // do(C,A,t) exists only if step t+1 is live: false at the last step
        const auto a = args_of({Sort::kCar, Sort::kAction});
        const std::string atom = fmt::format("do({},$T)", fmt::join(a, ","));
        return inline_node(free, {atom}, "not " + atom);
      }
      case Op::kLeft: {
        const std::string a = term(f.terms.at(0), env, Sort::kLane, free);
        const std::string b = term(f.terms.at(1), env, Sort::kLane, free);
        // both lanes on the road (the HTSL evaluator's rule): lane(b), and a = b - 1 >= 0 as lanes are >= 0
        return inline_node(free, {fmt::format("{}+1 == {}", a, b), fmt::format("lane({})", b)});
      }
      case Op::kEq: case Op::kNeq: case Op::kLe: case Op::kLt: case Op::kGe: case Op::kGt: {
        Sort s = Sort::kDist;
        if (f.op == Op::kEq || f.op == Op::kNeq) {
          s = term_sort(f.terms.at(0), env);
          if (f.terms.at(0).kind != Term::Kind::kVariable && f.terms.at(1).kind == Term::Kind::kVariable)
            s = term_sort(f.terms.at(1), env);
        }
        const std::string a = term(f.terms.at(0), env, s, free);
        const std::string b = term(f.terms.at(1), env, s, free);
        auto op = [](Op o) {
          return o == Op::kEq ? "==" : o == Op::kNeq ? "!=" : o == Op::kLe ? "<=" : o == Op::kLt ? "<" : o == Op::kGe ? ">=" : ">";
        };
        const Op negop = f.op == Op::kEq ? Op::kNeq : f.op == Op::kNeq ? Op::kEq : f.op == Op::kLe ? Op::kGt
                       : f.op == Op::kLt ? Op::kGe : f.op == Op::kGe ? Op::kLt : Op::kLe;
        return inline_node(free, {fmt::format("{} {} {}", a, op(f.op), b)}, fmt::format("{} {} {}", a, op(negop), b));
      }
      default: break;
    }
    if (f.op == Op::kForall || f.op == Op::kExists) {
      Env inner = env;
      std::vector<Var> bound;
      for (const auto& v : f.vars) {
        Var var{++var_counter_, v.sort};
        inner[v.name] = var;
        bound.push_back(var);
      }
      const Node c = compile(*f.children.at(0), inner);
      for (const Var& v : c.free)
        if (std::find(bound.begin(), bound.end(), v) == bound.end()) n.free.push_back(v);
      if (f.op == Op::kExists) return exists_node(n, c, bound);
      // forall: no counterexample, i.e. no binding of the bound variables that makes the body false
      Node cex = n;
      line(ref(cex, "t"), at_t(negated(c)), c.free);
      return inline_node(n.free, {"not " + ref(cex, "$T")}, ref(cex, "$T"));
    }
    // On a finite trace, F G phi and G F phi hold (at any step) iff phi holds at the last step: one time-free
    // atom instead of a chain over all steps, which spares the solver a case split over the step where G starts.
    if ((f.op == Op::kFinally && f.children.at(0)->op == Op::kGlobally) ||
        (f.op == Op::kGlobally && f.children.at(0)->op == Op::kFinally)) {
      const Node phi = compile(*f.children.at(0)->children.at(0), env);
      std::vector<std::string> args;
      for (const Var& v : phi.free) args.push_back(var_name(v.id));
      const std::string atom = args.empty() ? fresh_pred() : fmt::format("{}({})", fresh_pred(), fmt::join(args, ","));
      std::vector<std::string> body{"query(T)"};
      for (auto& l : lits_at(phi, "T")) body.push_back(std::move(l));
      for (auto& d : domains(phi.free)) body.push_back(std::move(d));
      rule_instances_ += combinations(phi.free);
      last_rules += fmt::format("{} :- {}.\n", atom, fmt::join(body, ", "));
      return inline_node(phi.free, {atom}, "not " + atom);
    }
    std::vector<Node> ch;
    for (const auto& c : f.children) ch.push_back(compile(*c, env));
    for (const Node& c : ch) n.free = merge(n.free, c.free);
    switch (f.op) {
      case Op::kNot: {
        const Node& c = ch.at(0);
        if (c.inl && !c.neg.empty() && c.lits.size() == 1) return inline_node(n.free, {c.neg}, c.lits[0]);
        const Node cn = named(c);
        return inline_node(n.free, {"not " + ref(cn, "$T")}, ref(cn, "$T"));
      }
      case Op::kAnd: {
        const Node a = ch.at(0).inl ? ch.at(0) : inline_node(ch.at(0).free, {ref(ch.at(0), "$T")});
        const Node b = ch.at(1).inl ? ch.at(1) : inline_node(ch.at(1).free, {ref(ch.at(1), "$T")});
        Node out = inline_node(n.free, cat(a.lits, b.lits));
        out.lit_vars = a.lit_vars;
        out.lit_vars.insert(out.lit_vars.end(), b.lit_vars.begin(), b.lit_vars.end());
        return out;
      }
      case Op::kOr:
        line(ref(n, "t"), lits_at(ch.at(0), "t"), n.free);
        line(ref(n, "t"), lits_at(ch.at(1), "t"), n.free);
        return n;
      case Op::kImplies:
        line(ref(n, "t"), at_t(negated(ch.at(0))), n.free);
        line(ref(n, "t"), lits_at(ch.at(1), "t"), n.free);
        return n;
      case Op::kIff:
        line(ref(n, "t"), cat(lits_at(ch.at(0), "t"), lits_at(ch.at(1), "t")), n.free);
        line(ref(n, "t"), at_t(cat(negated(ch.at(0)), negated(ch.at(1)))), n.free);
        return n;
      case Op::kNext:  // X phi: phi at t+1; false at the last step
        line(ref(n, "t"), cat(lits_at(ch.at(0), "t+1"), {"live(t+1)"}), n.free);
        return n;
      case Op::kFinally:  // F phi = phi | X F phi
        line(ref(n, "t"), lits_at(ch.at(0), "t"), n.free);
        line(ref(n, "t"), {ref(n, "t+1"), "live(t+1)"}, n.free);
        return n;
      case Op::kGlobally:  // G phi = phi & (last step | X G phi)
        line(ref(n, "t"), cat(lits_at(ch.at(0), "t"), {"query(t)"}), n.free);
        line(ref(n, "t"), cat(lits_at(ch.at(0), "t"), {ref(n, "t+1"), "live(t+1)"}), n.free);
        return n;
      case Op::kUntil:  // a U b = b | (a & X (a U b))
        line(ref(n, "t"), lits_at(ch.at(1), "t"), n.free);
        line(ref(n, "t"), cat(lits_at(ch.at(0), "t"), {ref(n, "t+1"), "live(t+1)"}), n.free);
        return n;
      default: throw InputError(fmt::format("{}: unsupported formula node", where_));
    }
  }

  const htsl::Scenario& sc_;
  std::string where_;
  double rule_instances_ = 0.0;  // of the rules written so far, per step
  int counter_ = 0;
  int var_counter_ = 0;
};

}  // namespace

std::string AspProgram::full_text() const {
  return "#program base.\n" + legend + base + "\n% ---- this call's snapshot S0 (assigned to the externals)\n" +
         "% Also set per solve call, not shown as facts: goal_on true for the goal search (false for the goal-free\n"
         "% one-step successors), shortest_best true iff w1 >= 0. To solve this text as the goal search with w1 >= 0,\n"
         "% add the facts `goal_on.` and `shortest_best.`\n" + snapshot +
         "\n#program state(t).  % t = 0..H\n" + state + "\n#program step(t).  % t = 1..H\n" + step +
         "\n#program check.\n" + check;
}

std::string AspProgram::shape_key() const { return base + '\x1f' + state + '\x1f' + step + '\x1f' + check; }

std::span<const htsl::Action> predicted_steps(const std::vector<htsl::Action>& actions, int horizon) {
  return std::span(actions).first(std::min(actions.size(), static_cast<std::size_t>(std::max(horizon, 0))));
}

AspProgram compile_program(const ReasoningProblem& problem, const htsl::Formula& goal, int horizon,
                           bool fixed_order) {
  const htsl::Scenario& sc = problem.snapshot;
  const htsl::LogicalState& s0 = sc.states.at(0);
  const std::size_t n = sc.cars.size();
  AspProgram p;
  p.horizon = horizon;
  p.legend = "% car numbers:";
  for (std::size_t i = 0; i < n; ++i) p.legend += fmt::format(" {}={}", i, sc.cars[i]);
  p.legend += "\n";
  std::string& b = p.base;
  b += fmt::format("lanes({}).\ncar(0..{}).\nhorizon({}).\n", sc.num_lanes, n - 1, horizon);
  // Cars whose distances may change: the ego and other cars with a predicted inc_dist/dec_dist. A pair
  // of two others cars that never do either keeps its class, so it is a time-free sd/3 instead of
  // per-step atoms and rules.
  p.moves.assign(n, 0);
  p.moves[0] = 1;
  for (const auto& [car, acts] : problem.predictions) {
    const auto idx = sc.car_index(car);
    if (!idx) throw InputError(fmt::format("prediction: unknown car '{}'", car));
    for (htsl::Action a : predicted_steps(acts, horizon))
      if (a == htsl::Action::kIncDist || a == htsl::Action::kDecDist) p.moves[*idx] = 1;
  }
  p.lane_moves.assign(n, 0);
  p.acts.assign(n, 0);
  p.lane_moves[0] = p.acts[0] = 1;
  for (const auto& [car, acts] : problem.predictions) {
    const std::size_t idx = *sc.car_index(car);
    p.acts[idx] = 1;
    for (htsl::Action a : predicted_steps(acts, horizon))
      if (a == htsl::Action::kCutLeft || a == htsl::Action::kCutRight) p.lane_moves[idx] = 1;
  }
  for (std::size_t i = 1; i < n; ++i)
    if (!p.lane_moves[i]) b += fmt::format("lanefix({}). ", i);
  b += "\n";
  std::vector<std::pair<int, int>> predicted_pairs;  // the gp pairs: classes that follow predictions
  for (std::size_t i = 0; i < n; ++i) p.snapshot += fmt::format("on0({},{}). ", i, s0.lane[i]);
  p.snapshot += "\n";
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j) {
      if (!p.moves[i] && !p.moves[j]) {
        b += fmt::format("fp({},{}). ", i, j);
        p.snapshot += fmt::format("sd({},{},{}). ", i, j, s0.d(i, j));
      } else {
        if (i == 0 && !p.moves[j]) {
          b += fmt::format("ef({}). ", j);
        } else {
          b += fmt::format("gp({},{}). ", i, j);
          predicted_pairs.emplace_back(static_cast<int>(i), static_cast<int>(j));
        }
        p.snapshot += fmt::format("d0({},{},{}). ", i, j, s0.d(i, j));
      }
    }
  b += "\n";
  for (const auto& [car, acts] : problem.predictions) {
    const auto idx = sc.car_index(car);
    const auto steps = predicted_steps(acts, horizon);
    for (std::size_t t = 0; t < steps.size(); ++t)
      b += fmt::format("pred({},{},{}). haspred({},{}). ", *idx, htsl::to_string(steps[t]), t, *idx, t);
    b += "\n";
  }
  b += kBaseRules;
  std::vector<std::size_t> positive_preferences;
  for (std::size_t k = 0; k < problem.preferences.size(); ++k)
    if (problem.preferences[k].utility > 0) positive_preferences.push_back(k);
  // Without preferences the fixed order is as fast as the solver's (docs/reasoning.md, "Heuristic and witness
  // order").
  add_search_order(p, static_cast<int>(n), horizon, predicted_pairs, positive_preferences,
                   fixed_order || problem.preferences.empty());
  // With preferences only in the fixed order: in the solver's order the keep rule measured slower (reasoning.md).
  const bool no_preferences = problem.preferences.empty();
  if (problem.predictions.empty() && (no_preferences || (fixed_order && stutter_invariant(problem.preferences)))) {
    b += kNoKeepAfterStepZero;
    if (no_preferences) b += kNoUndoneCut;
  }

  Compiler comp(sc, "goal");
  p.state = kStateRules;
  p.state += "% ---- HTSL formulas at t\n";
  // Goal F phi: phi at the last step n, and at no step 1..n-1.
  const Node g = comp.named(comp.compile_closed(*goal.children.at(0)));
  std::string goal_rules = "% ---- goal F phi: at the last step and at no earlier step after S0\n";
  goal_rules += fmt::format(":- query(t), goal_on, not {0}.\n:- {0}, goal_on, live(t), t > 0, not query(t).\n",
                            Compiler::ref(g, "t"));
  p.check = kCheckRules;
  p.check += "% ---- preferences: psat(K) iff preference K holds at step 0 of the scenario\n";
  for (std::size_t k = 0; k < problem.preferences.size(); ++k) {
    const auto& pref = problem.preferences[k];
    if (!pref.formula) throw InputError(fmt::format("preferences[{}]: no formula", k));
    comp.set_where(pref.source.empty() ? fmt::format("preferences[{}]", k) : pref.source);
    const Node pn = comp.compile_closed(*pref.formula);
    const auto body = Compiler::lits_at(pn, "0");
    p.check += body.empty() ? fmt::format("psat({}).\n", k) : fmt::format("psat({}) :- {}.\n", k, fmt::join(body, ", "));
    p.check += fmt::format("putil({},{}).\n", k, pref.utility);
    p.pref_utility.push_back(pref.utility);
  }
  // Each rule has an instance per combination of its variables, so k car variables under one quantifier, joined
  // by a disjunction, make cars^k, and the time budget does not cover grounding (review 32: 4 of them over 33
  // cars took 86 s and 2.75 GB; review 33: 15 formulas each under a per-formula cap took 42 s at H = 64).
  p.rule_instances = comp.rule_instances() * (horizon + 1);
  if (p.rule_instances > kMaxRuleInstances) {
    const auto largest = std::max_element(comp.per_formula.begin(), comp.per_formula.end(),
                                          [](const auto& a, const auto& b) { return a.second < b.second; });
    throw InputError(fmt::format(
        "{}: too large to ground: the goal's and preferences' rules have about {:.3g} instances over the {} steps "
        "({} cars, {} lanes), more than {:.0f}, and this formula has the most ({:.3g} per step); use fewer "
        "variables under one quantifier (each car variable multiplies them by the number of cars), fewer "
        "formulas or a shorter horizon",
        largest->first, p.rule_instances, horizon + 1, sc.cars.size(), sc.num_lanes, kMaxRuleInstances,
        largest->second));
  }
  p.state += comp.state_rules + goal_rules;
  if (!comp.last_rules.empty()) p.check += "% ---- F G phi / G F phi: phi at the last step\n" + comp.last_rules;
  p.step = kStepRules;
  return p;
}

}  // namespace lgl::reasoning
