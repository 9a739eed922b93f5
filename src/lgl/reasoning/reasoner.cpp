#include "lgl/reasoning/reasoner.hpp"

#include <algorithm>
#include <array>
#include <condition_variable>
#include <deque>
#include <limits>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <stdexcept>
#include <thread>

#include <clingo.hh>
#include <fmt/format.h>

#include "lgl/htsl/parser.hpp"
#include "lgl/reasoning/asp_program.hpp"
#include "lgl/util/clock.hpp"
#include "lgl/util/error.hpp"

namespace lgl::reasoning {

using Clock = std::chrono::steady_clock;

const char* to_string(ReasoningStatus status) {
  switch (status) {
    case ReasoningStatus::kGoal: return "goal";
    case ReasoningStatus::kFallback: return "fallback";
    case ReasoningStatus::kUnsat: return "unsat";
    case ReasoningStatus::kTimeout: return "timeout";
  }
  return "?";
}

int progress(const htsl::LogicalState& s1) {
  int sum = 0;
  for (std::size_t c = 1; c < s1.lane.size(); ++c) sum += s1.d(0, c);
  return sum;
}

double utility_gain(double effi_part, double pref_part, double cons_part) {
  const double sum = effi_part + pref_part + cons_part;
  const double scale = std::max({std::abs(effi_part), std::abs(pref_part), std::abs(cons_part)});
  return std::abs(sum) <= 8.0 * std::numeric_limits<double>::epsilon() * scale ? 0.0 : sum;
}

double utility_difference(int n_a, int p_a, int n_b, int p_b, double w1, double w2) {
  return utility_gain(w1 * (static_cast<double>(n_b) - n_a), w2 * (static_cast<double>(p_a) - p_b));
}

bool goes_before_in_tie(const Candidate& a, const Candidate& b) {
  if (a.witness.length() != b.witness.length()) return a.witness.length() < b.witness.length();
  return progress(a.next) > progress(b.next);
}

bool ranks_before(const Candidate& a, const Candidate& b, double w1, double w2, double cons_part) {
  const double gain = utility_gain(w1 * (a.u_effi - b.u_effi), w2 * (a.u_pref - b.u_pref), cons_part);
  return gain != 0.0 ? gain > 0.0 : goes_before_in_tie(a, b);
}

htsl::FormulaPtr overtake_all_goal() {
  static const htsl::FormulaPtr goal =
      htsl::parse_formula("F forall c: c != ego -> (exists d: dist(c, ego, d) & d <= 0)", "<overtake_all>");
  return goal;
}

namespace {

int sign(int x) { return (x > 0) - (x < 0); }

// Walks a formula and checks car constants and action names against the snapshot.
void check_constants(const htsl::Formula& f, const htsl::Scenario& sc, const std::string& where) {
  for (const htsl::Term& t : f.terms) {
    if (t.kind == htsl::Term::Kind::kCar && !sc.car_index(t.name))
      throw InputError(fmt::format("{}: unknown or unselected car '{}'", where, t.name));
    if (t.kind == htsl::Term::Kind::kAction && !htsl::parse_action(t.name))
      throw InputError(fmt::format("{}: unknown action '{}'", where, t.name));
    // A lane the road lacks matches no car (htsl), but here it is a typo answered with a plausible result
    // (`F on(ego, 7)` on 3 lanes: a silent fallback), as a predicted cut off the road.
    if (t.kind == htsl::Term::Kind::kLane && t.value >= sc.num_lanes)
      throw InputError(fmt::format("{}: lane {} is not on the road (lanes 0..{})", where, t.value, sc.num_lanes - 1));
  }
  for (const auto& c : f.children) {
    if (!c) throw InputError(fmt::format("{}: malformed formula (null child)", where));
    check_constants(*c, sc, where);
  }
}

}  // namespace

void validate(const ReasoningParams& params, const ReasoningParamNames& names) {
  if (params.horizon < 1 || params.horizon > kMaxHorizon)
    throw InputError(fmt::format("{}: must be in 1..{}, got {}", names.horizon, kMaxHorizon, params.horizon));
  if (!std::isfinite(params.time_budget) || params.time_budget > kMaxTimeBudget)
    throw InputError(fmt::format("{}: must be at most {} s (<= 0: none), got {}", names.time_budget, kMaxTimeBudget,
                                 params.time_budget));
  for (const auto& [name, w] : {std::pair{names.w1, params.w1}, std::pair{names.w2, params.w2}, std::pair{names.w3, params.w3}})
    if (!std::isfinite(w) || std::abs(w) > kMaxWeight)
      throw InputError(fmt::format("{}: must be finite and at most {} in size, got {}", name, kMaxWeight, w));
  if (params.w3 < 0.0) throw InputError(fmt::format("{}: must be >= 0, got {}", names.w3, params.w3));
}

void validate_preferences(const std::vector<htsl::Preference>& preferences) {
  long long magnitude = 0;  // utility sums (in C++ and in clingo's #sum) must not overflow an int
  for (const htsl::Preference& p : preferences) magnitude += std::abs(static_cast<long long>(p.utility));
  if (magnitude > kMaxUtilityMagnitude)
    throw InputError(fmt::format("preferences: the utilities' magnitudes add up to {}, more than {}", magnitude,
                                 kMaxUtilityMagnitude));
  std::set<long long> sums{0};  // of every subset of the preferences seen so far
  for (const htsl::Preference& p : preferences) {
    if (p.utility == 0) continue;
    std::vector<long long> more;
    for (long long s : sums) more.push_back(s + p.utility);
    sums.insert(more.begin(), more.end());
    if (sums.size() > kMaxPreferenceLevels)
      throw InputError(fmt::format("preferences: their utilities have more than {} distinct sums (each is a level the "
                                   "solver tells apart); use fewer preferences or fewer distinct utilities",
                                   kMaxPreferenceLevels));
  }
}

void validate(const ReasoningProblem& problem) {
  const htsl::Scenario& sc = problem.snapshot;
  validate_preferences(problem.preferences);
  if (sc.states.size() != 1)
    throw InputError(fmt::format("snapshot: expected exactly one state, got {}", sc.states.size()));
  try {
    htsl::validate(sc);
  } catch (const std::invalid_argument& e) {
    throw InputError(fmt::format("snapshot: {}", e.what()));
  }
  const htsl::LogicalState& s0 = sc.states[0];
  for (std::size_t i = 1; i < sc.cars.size(); ++i)
    for (std::size_t j = 1; j < sc.cars.size(); ++j)
      if (i != j && s0.d(i, j) >= 1 && sign(s0.d(i, 0)) < sign(s0.d(j, 0)))
        throw InputError(fmt::format(
            "snapshot: inconsistent order: D({0},{1}) = {2} (ahead) but D({0},ego) = {3} and D({1},ego) = {4}",
            sc.cars[i], sc.cars[j], s0.d(i, j), s0.d(i, 0), s0.d(j, 0)));
  if (problem.goal) {
    const htsl::Formula& g = *problem.goal;
    if (g.op != htsl::Formula::Op::kFinally || g.children.size() != 1 || !g.children[0] ||
        !htsl::is_state_formula(*g.children[0]))
      throw InputError("goal: expected 'F phi' with phi a state formula (no X, F, G, U or occurs)");
    check_constants(g, sc, "goal");
  }
  for (std::size_t k = 0; k < problem.preferences.size(); ++k) {
    const auto& p = problem.preferences[k];
    const std::string where = p.source.empty() ? fmt::format("preferences[{}]", k) : p.source;
    if (!p.formula) throw InputError(fmt::format("{}: no formula", where));
    check_constants(*p.formula, sc, where);
  }
  for (const auto& [car, acts] : problem.predictions) {
    if (car == htsl::kEgo) throw InputError("prediction: the ego's actions are chosen, not predicted");
    if (!sc.car_index(car)) throw InputError(fmt::format("prediction: unknown or unselected car '{}'", car));
  }
}

// ---------------------------------------------------------------------------------------------
// Watchdog: one thread per Reasoner; interrupts the armed clingo Control when its deadline passes.
// Solving is synchronous (no async-solve overhead); clingo_control_interrupt is thread-safe.
class Watchdog {
 public:
  Watchdog() : thread_([this] { run(); }) {}
  ~Watchdog() {
    {
      std::lock_guard<std::mutex> lock(mu_);
      stop_ = true;
    }
    cv_.notify_all();
    thread_.join();
  }
  void arm(clingo_control_t* ctl, Clock::time_point deadline) {
    {
      std::lock_guard<std::mutex> lock(mu_);
      ctl_ = ctl;
      deadline_ = deadline;
      fired_ = false;
    }
    cv_.notify_all();
  }
  /// Returns whether the watchdog interrupted since arm(). No interrupt can happen after this returns.
  bool disarm() {
    std::lock_guard<std::mutex> lock(mu_);
    ctl_ = nullptr;
    return fired_;
  }

 private:
  void run() {
    std::unique_lock<std::mutex> lock(mu_);
    while (!stop_) {
      if (!ctl_) {
        cv_.wait(lock);
        continue;
      }
      if (Clock::now() >= deadline_) {
        clingo_control_interrupt(ctl_);
        ctl_ = nullptr;
        fired_ = true;
        continue;
      }
      cv_.wait_until(lock, deadline_);
    }
  }
  std::mutex mu_;
  std::condition_variable cv_;
  clingo_control_t* ctl_ = nullptr;
  bool fired_ = false;
  Clock::time_point deadline_{};
  bool stop_ = false;
  std::thread thread_;
};

namespace {


constexpr std::size_t kShapeCacheSize = 16;   // groundings kept (one per problem shape)
constexpr std::size_t kResultCacheSize = 32;  // results kept per shape

// Key of a candidate: the ego's first action, then S1's lanes and classes.
std::vector<int> candidate_key(htsl::Action a, const htsl::LogicalState& s1) {
  std::vector<int> key{static_cast<int>(a)};
  key.insert(key.end(), s1.lane.begin(), s1.lane.end());
  key.insert(key.end(), s1.dist.begin(), s1.dist.end());
  return key;
}

// One grounded program for every snapshot of one shape, with the literals the reasoner needs.
struct Shape {
  std::unique_ptr<Clingo::Control> ctl;
  std::string messages;  // clingo's errors (warnings are expected: e.g. atoms never defined)
  int cars = 0, lanes = 0, horizon = 0;
  std::vector<char> moves, lane_moves, acts;
  std::vector<int> pref_utility;
  // The same problem with H = 1, for the safe one-step successors (a far smaller program than this one with
  // the length fixed to 1), solved before the goal search; null if H = 1, and with preferences in the
  // solver's order (fixed_witness_order false), where solving it first measured slower.
  std::unique_ptr<Shape> one_step;
  // S0 externals: on0[c*M + l]; d0 / sd[(i*N + j)*5 + D + 2] (i < j)
  std::vector<Clingo::literal_t> on0, d0, sd;
  Clingo::literal_t goal_on = 0, shortest_best = 0;
  std::vector<Clingo::literal_t> end;  // end[n], n = 1..H
  struct Level {
    int length = 0, pref = 0;
    Clingo::literal_t lit = 0;
  };
  std::vector<Level> ok;  // ok(N,V): length N, preference utility V
  // The atoms of every step: a model is decoded by reading their truth (much cheaper than building its
  // symbols), and a class's improvement clause names its step-0 action and step-1 atoms.
  // do_[(t*N + c)*5 + a], on_[(t*N + c)*M + l], d_[((t*N + i)*N + j)*5 + D + 2] (varying pairs, i < j),
  // psat[k]; 0 where the atom does not exist
  std::vector<Clingo::literal_t> do_, on_, d_, psat;
  // Results of recent snapshots of this shape (keyed by S0 and weights; timeouts are not kept).
  std::map<std::vector<double>, ReasoningResult> results;
  std::deque<std::vector<double>> result_order;

  std::size_t pair(int i, int j, int d) const { return (static_cast<std::size_t>(i) * cars + j) * 5 + (d + 2); }
  std::size_t at(int t, std::size_t i) const { return static_cast<std::size_t>(t) * cars * cars * 5 + i; }
  std::size_t do_at(int t, int c, htsl::Action a) const {
    return (static_cast<std::size_t>(t) * cars + c) * 5 + static_cast<std::size_t>(a);
  }
  std::size_t on_at(int t, int c, int l) const { return (static_cast<std::size_t>(t) * cars + c) * lanes + l; }
};

std::unique_ptr<Shape> ground_shape(const AspProgram& prog, int cars, int lanes) {
  auto sh = std::make_unique<Shape>();
  sh->cars = cars;
  sh->lanes = lanes;
  sh->moves = prog.moves;
  sh->lane_moves = prog.lane_moves;
  sh->acts = prog.acts;
  sh->horizon = prog.horizon;
  sh->pref_utility = prog.pref_utility;
  Shape* raw = sh.get();
  // Domain heuristic: the #heuristic statements of the encoding (shorter scenarios first).
  sh->ctl = std::make_unique<Clingo::Control>(
      Clingo::StringSpan{"--models=0", "--heuristic=Domain"},
      [raw](Clingo::WarningCode code, char const* msg) {
        if (code == Clingo::WarningCode::RuntimeError || code == Clingo::WarningCode::Other) raw->messages += msg;
      },
      20);
  Clingo::Control& ctl = *sh->ctl;
  try {
    ctl.add("base", {}, prog.base.c_str());
    ctl.add("state", {"t"}, prog.state.c_str());
    ctl.add("step", {"t"}, prog.step.c_str());
    ctl.add("check", {}, prog.check.c_str());
    std::vector<Clingo::Symbol> nums;
    for (int t = 0; t <= prog.horizon; ++t) nums.push_back(Clingo::Number(t));
    std::vector<Clingo::Part> parts{{"base", {}}};
    for (int t = 0; t <= prog.horizon; ++t) parts.emplace_back("state", Clingo::SymbolSpan{&nums[t], 1});
    for (int t = 1; t <= prog.horizon; ++t) parts.emplace_back("step", Clingo::SymbolSpan{&nums[t], 1});
    parts.emplace_back("check", Clingo::SymbolSpan{});
    ctl.ground(parts);
  } catch (const std::exception& e) {
    throw std::runtime_error(fmt::format("clingo: {}: {}", e.what(), sh->messages));
  }
  const std::size_t n = static_cast<std::size_t>(cars), m = static_cast<std::size_t>(lanes);
  sh->on0.assign(n * m, 0);
  sh->d0.assign(n * n * 5, 0);
  sh->sd.assign(n * n * 5, 0);
  sh->end.assign(prog.horizon + 1, 0);
  const std::size_t steps = static_cast<std::size_t>(prog.horizon) + 1;
  sh->do_.assign(steps * n * 5, 0);
  sh->on_.assign(steps * n * m, 0);
  sh->d_.assign(steps * n * n * 5, 0);
  sh->psat.assign(prog.pref_utility.size(), 0);
  const Clingo::SymbolicAtoms atoms = ctl.symbolic_atoms();
  auto each = [&](const char* name, int arity, auto&& fn) {
    for (auto it = atoms.begin(Clingo::Signature(name, arity)); it != atoms.end(); ++it)
      fn((*it).symbol().arguments(), (*it).literal());
  };
  each("on0", 2, [&](auto args, Clingo::literal_t l) { sh->on0[args[0].number() * m + args[1].number()] = l; });
  each("d0", 3, [&](auto args, Clingo::literal_t l) { sh->d0[sh->pair(args[0].number(), args[1].number(), args[2].number())] = l; });
  each("sd", 3, [&](auto args, Clingo::literal_t l) { sh->sd[sh->pair(args[0].number(), args[1].number(), args[2].number())] = l; });
  each("end", 1, [&](auto args, Clingo::literal_t l) { sh->end.at(args[0].number()) = l; });
  each("on", 3, [&](auto args, Clingo::literal_t l) {
    const int c = args[0].number(), lane = args[1].number(), t = args[2].number();
    if (t <= prog.horizon) sh->on_[sh->on_at(t, c, lane)] = l;
  });
  each("d", 4, [&](auto args, Clingo::literal_t l) {
    const std::size_t k = sh->pair(args[0].number(), args[1].number(), args[2].number());
    const int t = args[3].number();
    if (t <= prog.horizon) sh->d_[sh->at(t, k)] = l;
  });
  each("do", 3, [&](auto args, Clingo::literal_t l) {
    const htsl::Action a = *htsl::parse_action(args[1].name());
    const int c = args[0].number(), t = args[2].number();
    if (t < prog.horizon) sh->do_[sh->do_at(t, c, a)] = l;
  });
  each("psat", 1, [&](auto args, Clingo::literal_t l) { sh->psat.at(args[0].number()) = l; });
  each("ok", 2, [&](auto args, Clingo::literal_t l) { sh->ok.push_back({args[0].number(), args[1].number(), l}); });
  each("goal_on", 0, [&](auto, Clingo::literal_t l) { sh->goal_on = l; });
  each("shortest_best", 0, [&](auto, Clingo::literal_t l) { sh->shortest_best = l; });
  // The S0 externals and goal_on are set per solve call by assumptions.
  for (const auto* v : {&sh->on0, &sh->d0, &sh->sd})
    for (Clingo::literal_t l : *v)
      if (l != 0) ctl.assign_external(l, Clingo::TruthValue::Free);
  for (Clingo::literal_t l : {sh->goal_on, sh->shortest_best})
    if (l != 0) ctl.assign_external(l, Clingo::TruthValue::Free);
  // clasp translates the program to clauses at the first solve call: do it now, under contradictory
  // assumptions (no search), so that it counts as grounding, not against the first call's budget.
  if (sh->goal_on != 0) {
    const std::array<Clingo::literal_t, 2> contradiction{sh->goal_on, -sh->goal_on};
    ctl.solve(Clingo::LiteralSpan{contradiction.data(), contradiction.size()}).get();
  }
  return sh;
}

// Assumptions fixing the externals to S0.
std::vector<Clingo::literal_t> snapshot_assumptions(const Shape& sh, const htsl::LogicalState& s0) {
  std::vector<Clingo::literal_t> out;
  for (int c = 0; c < sh.cars; ++c)
    for (int l = 0; l < sh.lanes; ++l)
      if (const Clingo::literal_t lit = sh.on0[static_cast<std::size_t>(c * sh.lanes + l)]; lit != 0)
        out.push_back(s0.lane[c] == l ? lit : -lit);
  for (int i = 0; i < sh.cars; ++i)
    for (int j = i + 1; j < sh.cars; ++j)
      for (int d = -2; d <= 2; ++d) {
        const auto& table = sh.moves[i] || sh.moves[j] ? sh.d0 : sh.sd;
        if (const Clingo::literal_t lit = table[sh.pair(i, j, d)]; lit != 0) out.push_back(s0.d(i, j) == d ? lit : -lit);
      }
  return out;
}

// Decodes one model into a scenario and its preference utility, reading the truth of the shape's atoms.
struct Decoded {
  htsl::Scenario scenario;
  int u_pref = 0;
};

Decoded decode(const Clingo::Model& model, const Shape& sh, const htsl::Scenario& s0) {
  auto is_true = [&](Clingo::literal_t l) { return l != 0 && model.is_true(l); };
  int length = 0;
  for (int t = 1; t <= sh.horizon && length == 0; ++t)
    if (is_true(sh.end[static_cast<std::size_t>(t)])) length = t;
  Decoded out;
  htsl::Scenario& sc = out.scenario;
  sc.num_lanes = s0.num_lanes;
  sc.cars = s0.cars;
  const int n = sh.cars;
  sc.states.assign(static_cast<std::size_t>(length) + 1, s0.states[0]);
  sc.actions.assign(static_cast<std::size_t>(length), std::vector<htsl::Action>(static_cast<std::size_t>(n), htsl::Action::kKeep));
  for (int t = 0; t < length; ++t)
    for (int c = 0; c < n; ++c)
      if (sh.acts[static_cast<std::size_t>(c)])
        for (int a = 0; a < 5; ++a)
          if (is_true(sh.do_[sh.do_at(t, c, static_cast<htsl::Action>(a))])) sc.actions[t][c] = static_cast<htsl::Action>(a);
  for (int t = 1; t <= length; ++t) {
    htsl::LogicalState& st = sc.states[static_cast<std::size_t>(t)];
    st = sc.states[static_cast<std::size_t>(t) - 1];
    for (int c = 0; c < n; ++c)
      if (sh.lane_moves[static_cast<std::size_t>(c)])
        for (int l = 0; l < sh.lanes; ++l)
          if (is_true(sh.on_[sh.on_at(t, c, l)])) st.lane[static_cast<std::size_t>(c)] = l;
    // a class moves by at most one per step
    for (int i = 0; i < n; ++i)
      for (int j = i + 1; j < n; ++j)
        if (sh.moves[static_cast<std::size_t>(i)] || sh.moves[static_cast<std::size_t>(j)]) {
          const int prev = st.d(i, j);
          for (int d = std::max(-2, prev - 1); d <= std::min(2, prev + 1); ++d)
            if (is_true(sh.d_[sh.at(t, sh.pair(i, j, d))])) st.set_d(i, j, d);
        }
  }
  for (std::size_t k = 0; k < sh.psat.size(); ++k)
    if (is_true(sh.psat[k])) out.u_pref += sh.pref_utility[k];
  return out;
}

// Collects candidates from the models of one solve call. Every model must improve its (A0, S1) class: a
// shorter scenario (the minimal length), a higher utility, or an equally good shorter witness. After each
// model a clause valid for this solve call only says so: not this class, or one of the (length,
// preference level) pairs ok(N,V) that would still improve it. So the solver never returns a scenario that
// cannot change the answer, and when it reports no more models the answer is exact.
struct Collector {
  const ReasoningParams* params = nullptr;
  const Shape* shape = nullptr;
  const htsl::Scenario* s0 = nullptr;
  std::vector<Candidate> candidates;
  std::map<std::vector<int>, std::size_t> index;
  long models = 0;
  std::vector<Clingo::literal_t> clause;
  // Early stop: the (A0, S1) classes of the safe one-step successors, a superset of the goal-reaching ones
  // (null: unknown). improvable_upto[i]: the longest length at which candidate i could still improve.
  const std::map<std::vector<int>, std::size_t>* expected = nullptr;
  std::vector<int> improvable_upto;
  int last_length = 0;
  int ruled_out_above = 0;  // lengths above it are ruled out (rule_out_longer); set to H by the solve
  int lengths_ruled_out = 0;
  double solve_ms = 0.0, last_model_ms = 0.0;  // wall time of the solve call, and of its last model [ms]

  // True when no further model can change the answer: every expected class has been found, and none can
  // improve at the current length or later. Shorter lengths are exhausted, as the domain heuristic decides
  // the length first, shortest first (so models come in non-decreasing length).
  bool complete() const {
    if (expected == nullptr || candidates.size() < expected->size()) return false;
    for (int upto : improvable_upto)
      if (upto >= last_length) return false;
    return true;
  }

  // The candidates in canonical order (ego action, then S1: the key order of `index`), so that the result
  // does not depend on the order in which the solver, whose learnt state is kept between calls, found them.
  std::vector<Candidate> take_in_key_order() {
    std::vector<Candidate> out;
    out.reserve(candidates.size());
    for (const auto& [key, i] : index) out.push_back(std::move(candidates[i]));
    return out;
  }

  double utility(int length, int u_pref) const {  // + 0.0: w1 = 0 and w2 * u_pref = -0.0 wrote "-0.0" (review 32)
    return params->w1 * -static_cast<double>(length) + params->w2 * static_cast<double>(u_pref) + 0.0;
  }
  // U(length, u_pref) - U(c's witness), exactly 0 on a tie (utility_difference).
  double gain_over(int length, int u_pref, const Candidate& c) const {
    return utility_difference(length, u_pref, static_cast<int>(c.witness.length()), c.u_pref, params->w1, params->w2);
  }

  void add(const Clingo::Model& m) {
    ++models;
    Decoded dec = decode(m, *shape, *s0);
    const int length = static_cast<int>(dec.scenario.actions.size());
    const double u = utility(length, dec.u_pref);
    last_length = std::max(last_length, length);
    const htsl::Action a0 = dec.scenario.actions.at(0).at(0);
    const htsl::LogicalState& s1 = dec.scenario.states.at(1);
    const auto key = candidate_key(a0, s1);
    auto it = index.find(key);
    if (it == index.end()) {
      Candidate c;
      c.action = a0;
      c.next = s1;
      c.length = length;
      c.u_effi = -static_cast<double>(length);
      c.u_pref = dec.u_pref;
      c.utility = u;
      c.witness = std::move(dec.scenario);
      it = index.emplace(key, candidates.size()).first;
      candidates.push_back(std::move(c));
      improvable_upto.push_back(0);
    } else {
      Candidate& c = candidates[it->second];
      c.length = std::min(c.length, length);
      const double gain = gain_over(length, dec.u_pref, c);
      if (gain > 0.0 || (gain == 0.0 && static_cast<std::size_t>(length) < c.witness.length())) {
        c.u_effi = -static_cast<double>(length);
        c.u_pref = dec.u_pref;
        c.utility = u;
        c.witness = std::move(dec.scenario);
      }
    }
    improvable_upto[it->second] = exclude_unless_better(m, candidates[it->second]);
    if (expected != nullptr && candidates.size() >= expected->size() && !complete()) rule_out_longer(m);
  }

  // Every expected class has been found, so every further model is of one of them, and none can improve
  // past the longest length in improvable_upto: the lengths beyond it are ruled out at once (clauses for this
  // solve call), instead of being proven empty one by one. With preferences a class can improve later than its
  // first model, and the search goes on up to that length.
  void rule_out_longer(const Clingo::Model& m) {
    const int upto = improvable_upto.empty() ? 0 : *std::max_element(improvable_upto.begin(), improvable_upto.end());
    for (; ruled_out_above > std::max(upto, 1); --ruled_out_above) {
      const Clingo::literal_t no = -shape->end.at(static_cast<std::size_t>(ruled_out_above));
      m.context().add_clause(Clingo::LiteralSpan{&no, 1});
      ++lengths_ruled_out;
    }
  }

  // Returns the longest length at which the class could still improve (0: none).
  int exclude_unless_better(const Clingo::Model& m, const Candidate& c) {
    const Shape& sh = *shape;
    clause.clear();
    auto neg = [&](Clingo::literal_t l) {
      if (l == 0) return false;
      clause.push_back(-l);
      return true;
    };
    // the class: A0 (the ego's action in step 0) and S1 (the atoms of snapshot 1)
    bool ok = neg(sh.do_[sh.do_at(0, 0, c.action)]);
    for (int i = 0; ok && i < sh.cars; ++i) ok = neg(sh.on_[sh.on_at(1, i, c.next.lane[i])]);
    for (int i = 0; ok && i < sh.cars; ++i)
      for (int j = i + 1; ok && j < sh.cars; ++j)
        if (sh.moves[i] || sh.moves[j]) ok = neg(sh.d_[sh.at(1, sh.pair(i, j, c.next.d(i, j)))]);
    if (!ok) return sh.horizon;  // cannot happen for a decoded S1; without the clause the search is only slower
    const int wl = static_cast<int>(c.witness.length());
    int upto = 0;
    for (const Shape::Level& lv : sh.ok) {
      const double gain = gain_over(lv.length, lv.pref, c);
      if (gain > 0.0 || (gain == 0.0 && lv.length < wl) || lv.length < c.length) {
        clause.push_back(lv.lit);
        upto = std::max(upto, lv.length);
      }
    }
    m.context().add_clause(Clingo::LiteralSpan{clause.data(), clause.size()});
    return upto;
  }
};

// The deadline passed after a solve had ended (or while it failed): clingo keeps such an interrupt for the
// next solve call of that Control, which would then stop at once. A solve under contradictory assumptions
// takes it now.
void take_pending_interrupt(Shape& sh) {
  const Clingo::literal_t l = sh.goal_on != 0 ? sh.goal_on : sh.end.at(1);
  const std::array<Clingo::literal_t, 2> contradiction{l, -l};
  sh.ctl->solve(Clingo::LiteralSpan{contradiction.data(), contradiction.size()}).get();
}

int select_best(const std::vector<Candidate>& cands, const ReasoningParams& params) {
  int best = cands.empty() ? -1 : 0;
  for (std::size_t i = 1; i < cands.size(); ++i)
    if (ranks_before(cands[i], cands[static_cast<std::size_t>(best)], params.w1, params.w2)) best = static_cast<int>(i);
  return best;
}

// Appends the formula's whole tree to `key` (operators, terms with kind, sort and value, bound variables)
// and collects the car ids it names.
void serialize(const htsl::Formula& f, std::string& key, std::set<std::string>& cars) {
  key += fmt::format("({}", static_cast<int>(f.op));
  for (const htsl::Term& t : f.terms) {
    key += fmt::format(" {}.{}.{}:{}.{}", static_cast<int>(t.kind), static_cast<int>(t.sort), t.name.size(), t.name, t.value);
    if (t.kind == htsl::Term::Kind::kCar) cars.insert(t.name);
  }
  for (const htsl::Variable& v : f.vars) key += fmt::format(" v{}:{}.{}", v.name.size(), v.name, static_cast<int>(v.sort));
  for (const auto& c : f.children) serialize(*c, key, cars);
  key += ')';
}

// What compile_program's output (apart from the S0 facts and the legend) depends on: the number of cars
// and lanes, H, the search order, the formulas, the predictions and the indices of the cars that formulas
// and predictions name, not S0's values nor the other cars' ids. Cheaper than compiling (bench:
// BM_CompileProgram against BM_PrepareKnownShape).
std::string compile_inputs(const ReasoningProblem& problem, const htsl::Formula& goal, int horizon,
                           bool fixed_order) {
  const htsl::Scenario& sc = problem.snapshot;
  auto index_of = [&](const std::string& id) {
    const auto i = sc.car_index(id);
    return i ? std::to_string(*i) : std::string("?");
  };
  std::string key = fmt::format("{} {} {} {} goal", sc.cars.size(), sc.num_lanes, horizon, fixed_order ? 'f' : 's');
  std::set<std::string> named;
  serialize(goal, key, named);
  for (const htsl::Preference& pref : problem.preferences) {
    key += fmt::format(" pref {}", pref.utility);
    if (pref.formula) serialize(*pref.formula, key, named);
  }
  for (const auto& [car, acts] : problem.predictions) {
    key += " pred " + index_of(car);  // a prediction for an unknown car fails in compile_program
    for (htsl::Action a : predicted_steps(acts, horizon)) key += fmt::format(" {}", htsl::to_string(a));
  }
  for (const std::string& id : named) key += fmt::format(" {}:{}={}", id.size(), id, index_of(id));
  return key;
}

}  // namespace

struct Reasoner::Impl {
  Watchdog watchdog;
  // Groundings by shape key (least recently used last out).
  std::map<std::string, std::unique_ptr<Shape>> shapes;
  std::deque<std::string> shape_order;
  // Shape keys by compile_inputs, so that a call whose inputs were compiled before skips compile_program.
  std::map<std::string, std::string> shape_key_of;

  // The kept grounding of shape `key`, now the most recently used; null if there is none.
  Shape* kept(const std::string& key) {
    const auto it = shapes.find(key);
    if (it == shapes.end()) return nullptr;
    shape_order.erase(std::find(shape_order.begin(), shape_order.end(), key));
    shape_order.push_back(key);
    return it->second.get();
  }

  // The grounding for `problem` with `goal` and horizon H, compiled and grounded if needed.
  Shape& shape_of(const ReasoningProblem& problem, const htsl::Formula& goal, int horizon, bool fixed_order,
                  bool* grounded) {
    std::string inputs = compile_inputs(problem, goal, horizon, fixed_order);
    *grounded = false;
    if (auto known = shape_key_of.find(inputs); known != shape_key_of.end())
      if (Shape* sh = kept(known->second)) return *sh;
    const AspProgram prog = compile_program(problem, goal, horizon, fixed_order);
    std::string key = prog.shape_key();
    Shape* sh = kept(key);
    if (sh == nullptr) {
      *grounded = true;
      sh = &ground(prog, key, problem, goal, fixed_order);
    }
    if (shape_key_of.size() >= 16 * kShapeCacheSize) shape_key_of.clear();  // bounded; refilled as calls come
    shape_key_of[std::move(inputs)] = std::move(key);
    return *sh;
  }

  // Grounds `prog` (shape `key`), the program of `problem` with `goal`, evicting the least recently used
  // shape if the cache is full; most shapes also ground the problem with H = 1 for its one-step successors
  // (Shape::one_step).
  Shape& ground(const AspProgram& prog, const std::string& key, const ReasoningProblem& problem, const htsl::Formula& goal,
               bool fixed_order) {
    if (shapes.size() >= kShapeCacheSize) {
      shapes.erase(shape_order.front());
      shape_order.pop_front();
    }
    const int cars = static_cast<int>(problem.snapshot.cars.size()), lanes = problem.snapshot.num_lanes;
    auto sh = ground_shape(prog, cars, lanes);
    if (prog.horizon > 1 && (prog.pref_utility.empty() || fixed_order))
      sh->one_step = ground_shape(compile_program(problem, goal, 1), cars, lanes);
    Shape& ref = *sh;
    shapes.emplace(key, std::move(sh));
    shape_order.push_back(key);
    return ref;
  }
};

Reasoner::Reasoner(ReasoningParams params) : params_(params), impl_(std::make_unique<Impl>()) {
  validate(params_);  // here and in set_params(), the only ways to set them
}
Reasoner::~Reasoner() = default;

std::string Reasoner::program_text(const ReasoningProblem& problem) const {
  validate(problem);
  const htsl::FormulaPtr goal = problem.goal ? problem.goal : overtake_all_goal();
  return compile_program(problem, *goal, params_.horizon, params_.fixed_witness_order).full_text();
}

void Reasoner::prepare(const ReasoningProblem& problem) {
  validate(problem);
  const htsl::FormulaPtr goal = problem.goal ? problem.goal : overtake_all_goal();
  bool grounded = false;
  impl_->shape_of(problem, *goal, params_.horizon, params_.fixed_witness_order, &grounded);
}

ReasoningResult Reasoner::solve(const ReasoningProblem& problem) {
  validate(problem);
  const htsl::FormulaPtr goal = problem.goal ? problem.goal : overtake_all_goal();
  const htsl::LogicalState& s0 = problem.snapshot.states.at(0);

  ReasoningResult res;
  bool grounded = false;
  const auto ground_start = Clock::now();
  Shape& sh = impl_->shape_of(problem, *goal, params_.horizon, params_.fixed_witness_order, &grounded);
  if (grounded) res.stats.ground_ms = ms_since(ground_start);
  // The budget covers solving: grounding a new shape is a one-off cost per shape (prepare() pays it ahead).
  std::optional<Clock::time_point> deadline;
  if (params_.time_budget > 0.0)
    deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(params_.time_budget));

  std::vector<double> result_key{params_.w1, params_.w2};
  result_key.insert(result_key.end(), s0.lane.begin(), s0.lane.end());
  result_key.insert(result_key.end(), s0.dist.begin(), s0.dist.end());
  if (auto it = sh.results.find(result_key); it != sh.results.end()) {
    ReasoningResult hit = it->second;
    hit.stats = ReasoningStats{};
    hit.stats.cache_hit = true;
    // Same shape and S0 values, but the cars may have other ids: the witnesses name this call's cars.
    for (Candidate& c : hit.candidates) c.witness.cars = problem.snapshot.cars;
    return hit;
  }

  // Solves `shape` for S0 with the given extra assumptions into `col`; returns false if the budget ran out.
  auto solve_into = [&](Shape& shape, Collector& col, std::initializer_list<Clingo::literal_t> extra) {
    if (deadline && Clock::now() >= *deadline) return false;  // e.g. spent on the one-step solve
    std::vector<Clingo::literal_t> assume = snapshot_assumptions(shape, s0);
    if (shape.shortest_best != 0) assume.push_back(params_.w1 >= 0.0 ? shape.shortest_best : -shape.shortest_best);
    assume.insert(assume.end(), extra.begin(), extra.end());
    col.params = &params_;
    col.shape = &shape;
    col.ruled_out_above = shape.horizon;
    col.s0 = &problem.snapshot;
    const auto ts = Clock::now();
    if (deadline) impl_->watchdog.arm(shape.ctl->to_c(), *deadline);
    bool interrupted = false;
    try {
      auto handle = shape.ctl->solve(Clingo::LiteralSpan{assume.data(), assume.size()});
      bool stopped = false;
      for (const Clingo::Model& m : handle) {
        col.add(m);
        col.last_model_ms = ms_since(ts);
        if (col.complete()) {
          // the rest of the search could only prove that nothing changes (C API: the C++ cancel() of
          // clingo 5.4.1 frees the handle it still uses)
          Clingo::Detail::handle_error(clingo_solve_handle_cancel(handle.to_c()));
          stopped = true;
          break;
        }
      }
      interrupted = handle.get().is_interrupted() && !stopped;
      res.stats.early_stop = res.stats.early_stop || stopped;
    } catch (const std::exception& e) {
      if (deadline && impl_->watchdog.disarm()) take_pending_interrupt(shape);
      throw std::runtime_error(fmt::format("clingo: {}: {}", e.what(), shape.messages));
    }
    if (deadline && impl_->watchdog.disarm() && !interrupted) take_pending_interrupt(shape);
    col.solve_ms = ms_since(ts);
    res.stats.solve_ms += col.solve_ms;
    res.stats.models += col.models;
    ++res.stats.solves;
    {  // clasp's counters of the last solve call
      const Clingo::Statistics stats = shape.ctl->statistics();
      const Clingo::Statistics solvers = stats["solving"]["solvers"];
      res.stats.conflicts += static_cast<long>(static_cast<double>(solvers["conflicts"]));
      res.stats.choices += static_cast<long>(static_cast<double>(solvers["choices"]));
    }
    return !interrupted;
  };

  // The goal-free safe one-step successors: the fallback answer, and a superset of the goal-reaching
  // classes. They are computed first, on the shape's small H = 1 program, so that once the goal-reaching
  // search has found them all it can skip the lengths at which none can improve (Collector::rule_out_longer;
  // without preferences that is every length, and the search stops): the proof that nothing else exists
  // within H is otherwise a large part of the slow calls. Without Shape::one_step (preferences in the
  // solver's order, or H = 1) they are only computed if no scenario reaches the goal.
  Collector one_step;
  bool one_step_done = false;
  auto solve_one_step = [&] {
    Shape& one = sh.one_step ? *sh.one_step : sh;
    one_step_done = solve_into(one, one_step, {-one.goal_on, one.end.at(1)});
  };
  if (sh.one_step) solve_one_step();
  if (one_step_done && one_step.candidates.empty()) {
    res.status = ReasoningStatus::kUnsat;  // no safe successor, so no goal-reaching scenario either
  } else {
    Collector goal_col;
    if (one_step_done) goal_col.expected = &one_step.index;
    const bool complete = solve_into(sh, goal_col, {sh.goal_on});
    res.stats.goal_solve_ms = goal_col.solve_ms;
    res.stats.lengths_ruled_out = goal_col.lengths_ruled_out;
    res.stats.last_model_ms = goal_col.last_model_ms;
    if (!goal_col.candidates.empty()) {
      res.candidates = goal_col.take_in_key_order();
      res.status = complete ? ReasoningStatus::kGoal : ReasoningStatus::kTimeout;
    } else if (!complete) {
      res.status = ReasoningStatus::kTimeout;
    } else {
      // No scenario reaches the goal within H: the goal-free safe one-step successors.
      if (!sh.one_step) solve_one_step();
      res.candidates = one_step.take_in_key_order();
      if (!one_step_done) res.status = ReasoningStatus::kTimeout;
      else res.status = res.candidates.empty() ? ReasoningStatus::kUnsat : ReasoningStatus::kFallback;
      res.goal_free = res.status != ReasoningStatus::kUnsat;  // unsat has no candidates, with or without preferences
    }
  }
  res.stats.one_step_ms = one_step.solve_ms;
  res.selected = select_best(res.candidates, params_);
  if (res.status != ReasoningStatus::kTimeout) {
    if (sh.result_order.size() >= kResultCacheSize) {
      sh.results.erase(sh.result_order.front());
      sh.result_order.pop_front();
    }
    sh.results.emplace(result_key, res);
    sh.result_order.push_back(std::move(result_key));
  }
  return res;
}

}  // namespace lgl::reasoning
