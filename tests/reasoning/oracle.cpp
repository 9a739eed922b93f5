#include "oracle.hpp"

#include <algorithm>
#include <functional>
#include <stdexcept>
#include <tuple>
#include <unordered_map>

namespace oracle {
namespace {

using lgl::htsl::Formula;
using lgl::htsl::Term;
using Op = Formula::Op;

int sign(int x) { return (x > 0) - (x < 0); }

// ---------------------------------------------------------------------------------------------
// Grounded propositional LTLf formulas, hash-consed so that equal formulas have equal ids.
struct GNode {
  enum Kind { kT, kF, kDist, kOn, kOcc, kNot, kAnd, kOr, kNext, kFin, kGlob, kUntil } kind;
  int a = 0, b = 0, c = 0;
  auto tie() const { return std::make_tuple(static_cast<int>(kind), a, b, c); }
};

class Store {
 public:
  Store() {
    T = make({GNode::kT});
    F = make({GNode::kF});
  }
  int T = 0, F = 1;
  const GNode& at(int id) const { return nodes_[id]; }
  int make(GNode n) {
    auto key = n.tie();
    auto it = uniq_.find(key);
    if (it != uniq_.end()) return it->second;
    nodes_.push_back(n);
    const int id = static_cast<int>(nodes_.size()) - 1;
    uniq_.emplace(key, id);
    return id;
  }
  int neg(int x) {
    if (x == T) return F;
    if (x == F) return T;
    if (at(x).kind == GNode::kNot) return at(x).a;
    return make({GNode::kNot, x});
  }
  int conj(int x, int y) {
    if (x == F || y == F) return F;
    if (x == T) return y;
    if (y == T) return x;
    if (x == y) return x;
    if (x > y) std::swap(x, y);
    return make({GNode::kAnd, x, y});
  }
  int disj(int x, int y) {
    if (x == T || y == T) return T;
    if (x == F) return y;
    if (y == F) return x;
    if (x == y) return x;
    if (x > y) std::swap(x, y);
    return make({GNode::kOr, x, y});
  }
  int unary(GNode::Kind k, int x) { return make({k, x}); }
  int until(int x, int y) { return make({GNode::kUntil, x, y}); }

 private:
  std::vector<GNode> nodes_;
  std::map<std::tuple<int, int, int, int>, int> uniq_;
};

class Grounder {
 public:
  Grounder(Store& st, const Scenario& sc) : st_(st), sc_(sc) {}
  int ground(const Formula& f) { return g(f, {}); }

 private:
  using Env = std::map<std::string, int>;
  int value(const Term& t, const Env& env) {
    switch (t.kind) {
      case Term::Kind::kVariable: return env.at(t.name);
      case Term::Kind::kCar: {
        auto i = sc_.car_index(t.name);
        if (!i) throw std::runtime_error("oracle: unknown car " + t.name);
        return static_cast<int>(*i);
      }
      case Term::Kind::kLane: return t.value;
      case Term::Kind::kLeftmost: return 0;
      case Term::Kind::kRightmost: return sc_.num_lanes - 1;
      case Term::Kind::kDist: return t.value;
      case Term::Kind::kAction: return static_cast<int>(*lgl::htsl::parse_action(t.name));
    }
    return 0;
  }
  std::vector<int> domain(lgl::htsl::Sort s) {
    std::vector<int> d;
    switch (s) {
      case lgl::htsl::Sort::kCar: for (std::size_t i = 0; i < sc_.cars.size(); ++i) d.push_back(static_cast<int>(i)); break;
      case lgl::htsl::Sort::kLane: for (int l = 0; l < sc_.num_lanes; ++l) d.push_back(l); break;
      case lgl::htsl::Sort::kDist: for (int x = -2; x <= 2; ++x) d.push_back(x); break;
      case lgl::htsl::Sort::kAction: for (int a = 0; a < 5; ++a) d.push_back(a); break;
    }
    return d;
  }
  int quant(const Formula& f, const Env& env, std::size_t k) {
    if (k == f.vars.size()) return g(*f.children[0], env);
    int acc = f.op == Op::kForall ? st_.T : st_.F;
    for (int v : domain(f.vars[k].sort)) {
      Env e = env;
      e[f.vars[k].name] = v;
      const int x = quant(f, e, k + 1);
      acc = f.op == Op::kForall ? st_.conj(acc, x) : st_.disj(acc, x);
    }
    return acc;
  }
  int g(const Formula& f, const Env& env) {
    auto tv = [&](std::size_t i) { return value(f.terms.at(i), env); };
    auto b = [&](bool x) { return x ? st_.T : st_.F; };
    switch (f.op) {
      case Op::kTrue: return st_.T;
      case Op::kFalse: return st_.F;
      case Op::kDist: {
        const int i = tv(0), j = tv(1), d = tv(2);
        if (i == j) return b(d == 0);
        return st_.make({GNode::kDist, i, j, d});
      }
      case Op::kOn: return st_.make({GNode::kOn, tv(0), tv(1)});
      case Op::kLeft: return b(tv(0) >= 0 && tv(1) < sc_.num_lanes && tv(0) + 1 == tv(1));  // both lanes exist
      case Op::kOccurs: return st_.make({GNode::kOcc, tv(0), tv(1)});
      case Op::kEq: return b(tv(0) == tv(1));
      case Op::kNeq: return b(tv(0) != tv(1));
      case Op::kLe: return b(tv(0) <= tv(1));
      case Op::kLt: return b(tv(0) < tv(1));
      case Op::kGe: return b(tv(0) >= tv(1));
      case Op::kGt: return b(tv(0) > tv(1));
      case Op::kNot: return st_.neg(g(*f.children[0], env));
      case Op::kAnd: return st_.conj(g(*f.children[0], env), g(*f.children[1], env));
      case Op::kOr: return st_.disj(g(*f.children[0], env), g(*f.children[1], env));
      case Op::kImplies: return st_.disj(st_.neg(g(*f.children[0], env)), g(*f.children[1], env));
      case Op::kIff: {
        const int x = g(*f.children[0], env), y = g(*f.children[1], env);
        return st_.disj(st_.conj(x, y), st_.conj(st_.neg(x), st_.neg(y)));
      }
      case Op::kNext: return st_.unary(GNode::kNext, g(*f.children[0], env));
      case Op::kFinally: return st_.unary(GNode::kFin, g(*f.children[0], env));
      case Op::kGlobally: return st_.unary(GNode::kGlob, g(*f.children[0], env));
      case Op::kUntil: return st_.until(g(*f.children[0], env), g(*f.children[1], env));
      case Op::kForall:
      case Op::kExists: return quant(f, env, 0);
    }
    return st_.F;
  }
  Store& st_;
  const Scenario& sc_;
};

// LTLf progression of x through one state (s, acts; acts == nullptr at the last state).
class Progressor {
 public:
  explicit Progressor(Store& st) : st_(st) {}
  int prog(int x, const LogicalState& s, const std::vector<Action>* acts) {
    cache_.clear();
    return p(x, s, acts);
  }

 private:
  int p(int x, const LogicalState& s, const std::vector<Action>* acts) {
    auto it = cache_.find(x);
    if (it != cache_.end()) return it->second;
    const GNode n = st_.at(x);
    const bool last = acts == nullptr;
    int r = st_.F;
    switch (n.kind) {
      case GNode::kT: r = st_.T; break;
      case GNode::kF: r = st_.F; break;
      case GNode::kDist: r = s.d(n.a, n.b) == n.c ? st_.T : st_.F; break;
      case GNode::kOn: r = s.lane[n.a] == n.b ? st_.T : st_.F; break;
      case GNode::kOcc: r = (!last && static_cast<int>((*acts)[n.a]) == n.b) ? st_.T : st_.F; break;
      case GNode::kNot: r = st_.neg(p(n.a, s, acts)); break;
      case GNode::kAnd: r = st_.conj(p(n.a, s, acts), p(n.b, s, acts)); break;
      case GNode::kOr: r = st_.disj(p(n.a, s, acts), p(n.b, s, acts)); break;
      case GNode::kNext: r = last ? st_.F : n.a; break;
      case GNode::kFin: r = st_.disj(p(n.a, s, acts), last ? st_.F : x); break;
      case GNode::kGlob: r = st_.conj(p(n.a, s, acts), last ? st_.T : x); break;
      case GNode::kUntil: r = st_.disj(p(n.b, s, acts), st_.conj(p(n.a, s, acts), last ? st_.F : x)); break;
    }
    cache_[x] = r;
    return r;
  }
  Store& st_;
  std::unordered_map<int, int> cache_;
};

// ---------------------------------------------------------------------------------------------
// Transitions and safety, from the spec text.

int lane_delta(Action a) { return a == Action::kCutLeft ? -1 : a == Action::kCutRight ? 1 : 0; }
// +1: the car moves forward relative to everything (dec_dist closes the front gap), -1: back.
int effect(Action a) { return a == Action::kIncDist ? -1 : a == Action::kDecDist ? 1 : 0; }
bool moves(Action a) { return effect(a) != 0; }

// Allowed new values of D(i, j) given the old value and both actions.
std::vector<int> allowed(int d, Action ai, Action aj) {
  const int net = effect(ai) - effect(aj);  // D(i,j) grows when i moves forward or j moves back
  std::vector<int> out{d};
  if (net > 0 && d < 2) out.push_back(d + 1);
  if (net < 0 && d > -2) out.push_back(d - 1);
  if (net == 0 && moves(ai) && moves(aj)) {
    if (d < 2) out.push_back(d + 1);
    if (d > -2) out.push_back(d - 1);
  }
  return out;
}

std::vector<Action> actions_at(const Problem& p, int step, Action ego) {
  std::vector<Action> acts(p.s0.cars.size(), Action::kKeep);
  acts[0] = ego;
  for (const auto& [car, seq] : p.pred) {
    const auto i = p.s0.car_index(car);
    if (i && step < static_cast<int>(seq.size())) acts[*i] = seq[step];
  }
  return acts;
}

// Sign-order consistency of one snapshot.
bool consistent(const LogicalState& s) {
  const std::size_t n = s.lane.size();
  for (std::size_t i = 1; i < n; ++i)
    for (std::size_t j = 1; j < n; ++j)
      if (i != j && s.d(i, j) >= 1 && sign(s.d(i, 0)) < sign(s.d(j, 0))) return false;
  return true;
}

// R1-R3 on the state where the actions start.
bool safe_actions(const LogicalState& s, const std::vector<Action>& acts) {
  const std::size_t n = s.lane.size();
  for (std::size_t c2 = 0; c2 < n; ++c2) {
    for (std::size_t c1 = 0; c1 < n; ++c1) {
      if (c1 == c2) continue;
      const int d = s.d(c1, c2);
      if (acts[c2] == Action::kDecDist && s.lane[c1] == s.lane[c2] && (d == 0 || d == 1)) return false;
      if (acts[c2] == Action::kCutLeft && s.lane[c1] == s.lane[c2] - 1 && d >= -1 && d <= 1) return false;
      if (acts[c2] == Action::kCutRight && s.lane[c1] == s.lane[c2] + 1 && d >= -1 && d <= 1) return false;
    }
  }
  return true;
}

// R0 and C on the state the actions lead to.
bool safe_state(const LogicalState& s, const std::vector<Action>& acts) {
  const std::size_t n = s.lane.size();
  for (std::size_t c = 1; c < n; ++c) {
    if (s.lane[c] != s.lane[0]) continue;
    if (s.d(c, 0) == 1 || s.d(c, 0) == 0) return false;
  }
  for (std::size_t i = 1; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j)
      if (s.lane[i] == s.lane[j] && s.d(i, j) == 0 && (acts[i] != Action::kKeep || acts[j] != Action::kKeep))
        return false;
  return true;
}

// Is (s, acts) -> t a legal, safe step? (lanes, classes, at-least-one-change, consistency, safety)
bool legal_step(const LogicalState& s, const std::vector<Action>& acts, const LogicalState& t, int lanes) {
  const std::size_t n = s.lane.size();
  if (!safe_actions(s, acts)) return false;
  for (std::size_t c = 0; c < n; ++c) {
    const int l = s.lane[c] + lane_delta(acts[c]);
    if (l < 0 || l >= lanes || t.lane[c] != l) return false;
  }
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j) {
      const auto ok = allowed(s.d(i, j), acts[i], acts[j]);
      if (std::find(ok.begin(), ok.end(), t.d(i, j)) == ok.end()) return false;
    }
  for (std::size_t c = 0; c < n; ++c) {
    if (!moves(acts[c])) continue;
    bool changed = false;
    for (std::size_t x = 0; x < n; ++x) changed = changed || (x != c && s.d(c, x) != t.d(c, x));
    if (!changed) return false;
  }
  return consistent(t) && safe_state(t, acts);
}

struct Succ {
  std::vector<Action> acts;
  LogicalState next;
};

std::vector<Succ> successors(const Problem& p, const LogicalState& s, int step) {
  std::vector<Succ> out;
  const std::size_t n = s.lane.size();
  for (Action ego : lgl::htsl::kAllActions) {
    const std::vector<Action> acts = actions_at(p, step, ego);
    if (!safe_actions(s, acts)) continue;
    LogicalState base = s;
    bool lanes_ok = true;
    for (std::size_t c = 0; c < n; ++c) {
      base.lane[c] = s.lane[c] + lane_delta(acts[c]);
      lanes_ok = lanes_ok && base.lane[c] >= 0 && base.lane[c] < p.s0.num_lanes;
    }
    if (!lanes_ok) continue;
    std::vector<std::pair<std::size_t, std::size_t>> pairs;
    std::vector<std::vector<int>> options;
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = i + 1; j < n; ++j) {
        pairs.emplace_back(i, j);
        options.push_back(allowed(s.d(i, j), acts[i], acts[j]));
      }
    std::vector<std::size_t> pick(pairs.size(), 0);
    while (true) {
      LogicalState t = base;
      for (std::size_t k = 0; k < pairs.size(); ++k) t.set_d(pairs[k].first, pairs[k].second, options[k][pick[k]]);
      if (legal_step(s, acts, t, p.s0.num_lanes)) out.push_back({acts, t});
      std::size_t k = 0;
      while (k < pick.size() && ++pick[k] == options[k].size()) pick[k++] = 0;
      if (k == pick.size()) break;
    }
  }
  return out;
}

// A scenario from step i to its end with its key in the witness order (see first_witnesses): the ego's
// action ranks, then the D(ego, c) changes of the cars that never move by themselves, then the classes of
// the other pairs with a mover, each block in time order.
struct Suffix {
  std::vector<int> actions, unchanged, classes;
  std::vector<LogicalState> states;
  std::vector<std::vector<Action>> acts;
  bool operator<(const Suffix& o) const {
    return std::tie(actions, unchanged, classes) < std::tie(o.actions, o.unchanged, o.classes);
  }
};

int action_rank(Action a) {
  switch (a) {
    case Action::kDecDist: return 0;
    case Action::kCutLeft: return 1;
    case Action::kCutRight: return 2;
    case Action::kIncDist: return 3;
    case Action::kKeep: return 4;
  }
  return 5;
}

struct Search {
  const Problem& p;
  Store st;
  int goal = 0;
  std::vector<int> prefs;
  Progressor pr{st};
  // Step, state (lanes and classes) and the preferences' progressed formulas: what a suffix depends on.
  using MemoKey = std::tuple<int, std::vector<int>, std::vector<int>>;
  static MemoKey memo_key(int i, const LogicalState& s, const std::vector<int>& P) {
    std::vector<int> flat(s.lane.begin(), s.lane.end());
    flat.insert(flat.end(), s.dist.begin(), s.dist.end());
    return {i, std::move(flat), P};
  }
  std::map<MemoKey, std::set<std::pair<int, unsigned>>> memo;  // explore()

  explicit Search(const Problem& prob) : p(prob) {
    Grounder g(st, p.s0);
    goal = g.ground(*p.goal_phi);
    for (const auto& pf : p.prefs) prefs.push_back(g.ground(*pf.formula));
  }
  bool goal_at(const LogicalState& s) { return pr.prog(goal, s, nullptr) == st.T; }
  std::vector<int> progress(const std::vector<int>& P, const LogicalState& s, const std::vector<Action>* acts) {
    std::vector<int> out;
    for (int x : P) out.push_back(pr.prog(x, s, acts));
    return out;
  }
  unsigned mask(const std::vector<int>& final_values) {
    unsigned m = 0;
    for (std::size_t k = 0; k < final_values.size(); ++k)
      if (final_values[k] == st.T) m |= 1u << k;
    return m;
  }
  // Cars that change distances by themselves: the ego and predicted inc_dist/dec_dist within H.
  std::vector<bool> movers() const {
    std::vector<bool> m(p.s0.cars.size(), false);
    m[0] = true;
    for (const auto& [car, seq] : p.pred)
      for (int t = 0; t < static_cast<int>(seq.size()) && t < p.horizon; ++t)
        if (moves(seq[t])) m[*p.s0.car_index(car)] = true;
    return m;
  }
  const std::vector<bool> mover = movers();
  // The key of step s -> t (actions acts) in the witness order, prepended to `sub`.
  Suffix prepend(const LogicalState& s, const std::vector<Action>& acts, const LogicalState& t, Suffix sub) const {
    const std::vector<bool>& m = mover;
    const std::size_t n = s.lane.size();
    std::vector<int> unchanged, classes;
    for (std::size_t c = 1; c < n; ++c)
      if (!m[c]) unchanged.push_back(s.d(0, c) == t.d(0, c) ? 1 : 0);
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = i + 1; j < n; ++j)
        if ((m[i] || m[j]) && !(i == 0 && !m[j])) classes.push_back(t.d(i, j));
    sub.actions.insert(sub.actions.begin(), action_rank(acts[0]));
    sub.unchanged.insert(sub.unchanged.begin(), unchanged.begin(), unchanged.end());
    sub.classes.insert(sub.classes.begin(), classes.begin(), classes.end());
    sub.states.insert(sub.states.begin(), s);
    sub.acts.insert(sub.acts.begin(), acts);
    return sub;
  }
  std::map<MemoKey, std::map<std::pair<int, unsigned>, Suffix>> least_memo;
  // Per (length, mask) the least goal-reaching scenario from state s at step i.
  std::map<std::pair<int, unsigned>, Suffix> least(int i, const LogicalState& s, const std::vector<int>& P) {
    auto key = memo_key(i, s, P);
    auto it = least_memo.find(key);
    if (it != least_memo.end()) return it->second;
    std::map<std::pair<int, unsigned>, Suffix> res;
    if (goal_at(s)) {
      Suffix end;
      end.states.push_back(s);
      res.emplace(std::make_pair(i, mask(progress(P, s, nullptr))), end);
    } else if (i < p.horizon) {
      for (const Succ& x : successors(p, s, i))
        for (auto& [lm, sub] : least(i + 1, x.next, progress(P, s, &x.acts))) {
          Suffix cand = prepend(s, x.acts, x.next, sub);
          auto [pos, fresh] = res.emplace(lm, cand);
          if (!fresh && cand < pos->second) pos->second = std::move(cand);
        }
    }
    least_memo.emplace(std::move(key), res);
    return res;
  }
  std::set<std::pair<int, unsigned>> explore(int i, const LogicalState& s, const std::vector<int>& P) {
    auto key = memo_key(i, s, P);
    auto it = memo.find(key);
    if (it != memo.end()) return it->second;
    std::set<std::pair<int, unsigned>> res;
    if (goal_at(s)) {
      res.insert({i, mask(progress(P, s, nullptr))});
    } else if (i < p.horizon) {
      for (const Succ& x : successors(p, s, i)) {
        const auto P2 = progress(P, s, &x.acts);
        const auto sub = explore(i + 1, x.next, P2);
        res.insert(sub.begin(), sub.end());
      }
    }
    memo.emplace(std::move(key), res);
    return res;
  }
};

}  // namespace

std::vector<int> key_of(Action a, const LogicalState& s1) {
  std::vector<int> k{static_cast<int>(a)};
  k.insert(k.end(), s1.lane.begin(), s1.lane.end());
  k.insert(k.end(), s1.dist.begin(), s1.dist.end());
  return k;
}

std::map<std::vector<int>, Outcome> solve(const Problem& p) {
  Search search(p);
  std::map<std::vector<int>, Outcome> out;
  const LogicalState& s0 = p.s0.states.at(0);
  for (const Succ& x : successors(p, s0, 0)) {
    const auto P = search.progress(search.prefs, s0, &x.acts);
    const auto res = search.explore(1, x.next, P);
    if (res.empty()) continue;
    Outcome& o = out[key_of(x.acts[0], x.next)];
    o.action = x.acts[0];
    o.s1 = x.next;
    o.achievable.insert(res.begin(), res.end());
  }
  return out;
}

std::map<std::vector<int>, Outcome> one_step(const Problem& p) {
  Search search(p);
  std::map<std::vector<int>, Outcome> out;
  const LogicalState& s0 = p.s0.states.at(0);
  for (const Succ& x : successors(p, s0, 0)) {
    auto P = search.progress(search.prefs, s0, &x.acts);
    P = search.progress(P, x.next, nullptr);
    Outcome& o = out[key_of(x.acts[0], x.next)];
    o.action = x.acts[0];
    o.s1 = x.next;
    o.achievable.insert({1, search.mask(P)});
  }
  return out;
}

std::string check_scenario(const Problem& p, const Scenario& w, bool require_goal) {
  if (w.cars != p.s0.cars) return "cars differ from S0";
  if (w.num_lanes != p.s0.num_lanes) return "lane count differs";
  if (w.states.empty() || !(w.states[0] == p.s0.states[0])) return "S0 differs";
  if (w.actions.size() + 1 != w.states.size()) return "actions/states sizes";
  const int n = static_cast<int>(w.length());
  if (n < 1 || n > p.horizon) return "length " + std::to_string(n) + " outside 1..H";
  Search search(p);
  for (int i = 0; i < n; ++i) {
    const auto expect = actions_at(p, i, w.actions[i][0]);
    if (w.actions[i] != expect) return "step " + std::to_string(i) + ": other cars' actions differ from keep/prediction";
    if (!legal_step(w.states[i], w.actions[i], w.states[i + 1], p.s0.num_lanes))
      return "step " + std::to_string(i) + " -> " + std::to_string(i + 1) + " is not a legal safe transition";
    if (require_goal && i + 1 < n && search.goal_at(w.states[i + 1]))
      return "goal already holds at step " + std::to_string(i + 1);
  }
  if (require_goal && !search.goal_at(w.states[n])) return "goal does not hold at the last step";
  return "";
}

std::map<std::vector<int>, Scenario> first_witnesses(const Problem& p, const std::map<std::vector<int>, WitnessQuery>& queries) {
  Search search(p);
  const LogicalState& s0 = p.s0.states.at(0);
  // The preferences of positive utility that hold, in index order (the search decides them first, true first).
  auto holding = [&](unsigned m) {
    std::vector<bool> h;
    for (std::size_t k = 0; k < p.prefs.size(); ++k)
      if (p.prefs[k].utility > 0) h.push_back((m & (1u << k)) != 0);
    return h;
  };
  std::map<std::vector<int>, std::pair<std::vector<bool>, Suffix>> best;  // per class: holding, scenario
  for (const Succ& x : successors(p, s0, 0)) {
    const std::vector<int> key = key_of(x.acts[0], x.next);
    const auto q = queries.find(key);
    if (q == queries.end()) continue;
    for (auto& [lm, sub] : search.least(1, x.next, search.progress(search.prefs, s0, &x.acts))) {
      if (lm.first != q->second.length || !q->second.masks.count(lm.second)) continue;
      Suffix cand = search.prepend(s0, x.acts, x.next, sub);
      std::vector<bool> h = holding(lm.second);
      const auto b = best.find(key);
      if (b == best.end()) {
        best.emplace(key, std::make_pair(std::move(h), std::move(cand)));
      } else if (h > b->second.first || (h == b->second.first && cand < b->second.second)) {
        b->second = {std::move(h), std::move(cand)};
      }
    }
  }
  std::map<std::vector<int>, Scenario> out;
  for (auto& [key, hb] : best) {
    Scenario& w = out[key];
    w.num_lanes = p.s0.num_lanes;
    w.cars = p.s0.cars;
    w.states = std::move(hb.second.states);
    w.actions = std::move(hb.second.acts);
  }
  return out;
}

unsigned preference_mask(const Problem& p, const Scenario& w) {
  Search search(p);
  auto P = search.prefs;
  for (std::size_t i = 0; i < w.states.size(); ++i)
    P = search.progress(P, w.states[i], i < w.actions.size() ? &w.actions[i] : nullptr);
  return search.mask(P);
}

}  // namespace oracle
