#include "lgl/reasoning/reasoner.hpp"

#include <algorithm>
#include <condition_variable>
#include <deque>
#include <map>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <thread>

#include <clingo.hh>
#include <fmt/format.h>

#include "lgl/htsl/parser.hpp"
#include "lgl/reasoning/asp_program.hpp"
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
      throw InputError(fmt::format("{}: unknown car '{}'", where, t.name));
    if (t.kind == htsl::Term::Kind::kAction && !htsl::parse_action(t.name))
      throw InputError(fmt::format("{}: unknown action '{}'", where, t.name));
  }
  for (const auto& c : f.children) {
    if (!c) throw InputError(fmt::format("{}: malformed formula (null child)", where));
    check_constants(*c, sc, where);
  }
}

}  // namespace

void validate(const ReasoningProblem& problem) {
  const htsl::Scenario& sc = problem.snapshot;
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
      throw InputError("goal: expected 'F phi' with phi a state formula (no X, F, G, U)");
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
    if (!sc.car_index(car)) throw InputError(fmt::format("prediction: unknown car '{}'", car));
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
    }
    cv_.notify_all();
  }
  void disarm() {
    std::lock_guard<std::mutex> lock(mu_);
    ctl_ = nullptr;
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
        continue;
      }
      cv_.wait_until(lock, deadline_);
    }
  }
  std::mutex mu_;
  std::condition_variable cv_;
  clingo_control_t* ctl_ = nullptr;
  Clock::time_point deadline_{};
  bool stop_ = false;
  std::thread thread_;
};

struct Reasoner::Impl {
  Watchdog watchdog;
  // Results of recent problems, keyed by program text and weights: in a closed loop the logical snapshot
  // often stays the same for many cycles, and then the answer is reused instead of re-solved.
  std::map<std::string, ReasoningResult> cache;
  std::deque<std::string> cache_order;
  static constexpr std::size_t kCacheSize = 32;
};

Reasoner::Reasoner(ReasoningParams params) : params_(params), impl_(std::make_unique<Impl>()) {}
Reasoner::~Reasoner() = default;

namespace {

double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

// Decodes one model (shown atoms do/3, on/3, d/4, psat/2) into a scenario and the satisfied preferences.
struct Decoded {
  htsl::Scenario scenario;
  std::vector<int> psat;
};

Decoded decode(const Clingo::SymbolVector& syms, const htsl::Scenario& s0, int horizon) {
  Decoded out;
  htsl::Scenario& sc = out.scenario;
  sc.num_lanes = s0.num_lanes;
  sc.cars = s0.cars;
  const std::size_t n = sc.cars.size();
  sc.states.assign(horizon + 1, s0.states[0]);
  sc.actions.assign(horizon, std::vector<htsl::Action>(n, htsl::Action::kKeep));
  for (const Clingo::Symbol& s : syms) {
    const auto args = s.arguments();
    const char* name = s.name();
    if (name[0] == 'd' && name[1] == 'o') {
      const int t = args[2].number();
      if (t < horizon) sc.actions[t][args[0].number()] = *htsl::parse_action(args[1].name());
    } else if (name[0] == 'o') {
      const int t = args[2].number();
      if (t <= horizon) sc.states[t].lane[args[0].number()] = args[1].number();
    } else if (name[0] == 'd') {
      const int t = args[3].number();
      if (t <= horizon) sc.states[t].set_d(args[0].number(), args[1].number(), args[2].number());
    } else if (name[0] == 'p') {
      if (args[1].number() == horizon) out.psat.push_back(args[0].number());
    }
  }
  return out;
}

// Key of a candidate: the ego's first action, then S1's lanes and classes.
std::vector<int> candidate_key(htsl::Action a, const htsl::LogicalState& s1) {
  std::vector<int> key{static_cast<int>(a)};
  key.insert(key.end(), s1.lane.begin(), s1.lane.end());
  key.insert(key.end(), s1.dist.begin(), s1.dist.end());
  return key;
}

struct Collector {
  const ReasoningParams* params = nullptr;
  const AspProgram* prog = nullptr;
  const htsl::Scenario* s0 = nullptr;
  std::vector<Candidate> candidates;
  std::map<std::vector<int>, std::size_t> index;
  long models = 0;

  void add(const Clingo::Model& m, int horizon) {
    ++models;
    Decoded dec = decode(m.symbols(Clingo::ShowType::Shown), *s0, horizon);
    int u_pref = 0;
    for (int k : dec.psat) u_pref += prog->pref_utility.at(k);
    const double u_effi = -static_cast<double>(horizon);
    const double utility = params->w1 * u_effi + params->w2 * u_pref;
    const auto key = candidate_key(dec.scenario.actions[0][0], dec.scenario.states[1]);
    auto it = index.find(key);
    if (it == index.end()) {
      Candidate c;
      c.action = dec.scenario.actions[0][0];
      c.next = dec.scenario.states[1];
      c.length = horizon;
      c.u_effi = u_effi;
      c.u_pref = u_pref;
      c.utility = utility;
      c.witness = std::move(dec.scenario);
      index.emplace(key, candidates.size());
      candidates.push_back(std::move(c));
    } else if (utility > candidates[it->second].utility) {
      Candidate& c = candidates[it->second];
      c.u_effi = u_effi;
      c.u_pref = u_pref;
      c.utility = utility;
      c.witness = std::move(dec.scenario);
    }
  }
};

struct RunOutcome {
  std::vector<Candidate> candidates;  ///< goal-reaching
  std::vector<Candidate> one_step;    ///< goal-free safe one-step successors (the fallback)
  bool timed_out = false;
};

// One incremental run over horizons 1..horizon. At horizon 1 it first enumerates the goal-free one-step
// successors (goal_on false); every goal-reaching S1 is one of them, so each gets an atom s1class(K). A class
// that is already found and cannot improve any more (-w1*n + w2*max_pref <= its best utility) is excluded
// by an assumption at later horizons, and the run stops once every class is excluded. This prunes only
// scenarios that cannot change the result, so it is exact.
RunOutcome run_clingo(const ReasoningProblem& problem, const AspProgram& prog, const ReasoningParams& params,
                      int horizon, std::optional<Clock::time_point> deadline, Watchdog& watchdog,
                      ReasoningStats& stats) {
  RunOutcome out;
  Collector col, col1;
  for (Collector* c : {&col, &col1}) {
    c->params = &params;
    c->prog = &prog;
    c->s0 = &problem.snapshot;
  }
  int max_pref = 0;
  for (int u : prog.pref_utility) max_pref += std::max(0, u);

  auto t0 = Clock::now();
  std::string messages;  // clingo's errors (warnings are expected: e.g. atoms never defined)
  Clingo::Control ctl(
      {"--models=0", "--project=project"},
      [&messages](Clingo::WarningCode code, char const* msg) {
        if (code == Clingo::WarningCode::RuntimeError || code == Clingo::WarningCode::Other) messages += msg;
      },
      20);
  try {
    ctl.add("base", {}, prog.base.c_str());
    ctl.add("state", {"t"}, prog.state.c_str());
    ctl.add("step", {"t"}, prog.step.c_str());
    ctl.add("first", {}, prog.first.c_str());
    ctl.add("check", {"n"}, prog.check.c_str());
    {
      const Clingo::Symbol zero = Clingo::Number(0);
      std::vector<Clingo::Part> parts{{"base", {}}, {"state", {&zero, 1}}};
      ctl.ground(parts);
    }
    stats.ground_ms += ms_since(t0);

    // Solves the current program; returns false if interrupted.
    auto solve_into = [&](Collector& c, int n, std::vector<Clingo::literal_t> assumptions) {
      assumptions.erase(std::remove(assumptions.begin(), assumptions.end(), 0), assumptions.end());
      const auto ts = Clock::now();
      if (deadline) watchdog.arm(ctl.to_c(), *deadline);
      bool interrupted = false;
      {
        auto handle = ctl.solve(Clingo::LiteralSpan{assumptions.data(), assumptions.size()});
        for (const Clingo::Model& m : handle) c.add(m, n);
        interrupted = handle.get().is_interrupted();
      }
      if (deadline) watchdog.disarm();
      stats.solve_ms += ms_since(ts);
      return !interrupted;
    };

    const Clingo::Symbol goal_on = Clingo::Function("goal_on", {});
    std::vector<std::vector<int>> class_keys;
    std::vector<Clingo::literal_t> class_lits;  // s1class atom of class K (0: none)
    for (int n = 1; n <= horizon; ++n) {
      if (deadline && Clock::now() >= *deadline) {
        out.timed_out = true;
        break;
      }
      t0 = Clock::now();
      const Clingo::Symbol sym_n = Clingo::Number(n);
      ctl.release_external(Clingo::Function("query", {Clingo::Number(n - 1)}));
      std::vector<Clingo::Part> parts{{"step", {&sym_n, 1}}, {"state", {&sym_n, 1}}, {"check", {&sym_n, 1}}};
      if (n == 1) parts.emplace_back("first", Clingo::SymbolSpan{});
      ctl.ground(parts);
      ctl.assign_external(Clingo::Function("query", {sym_n}), Clingo::TruthValue::True);
      stats.ground_ms += ms_since(t0);
      if (deadline && Clock::now() >= *deadline) {  // grounding is not interruptible: check after it too
        out.timed_out = true;
        break;
      }

      if (n == 1) {
        ctl.assign_external(goal_on, Clingo::TruthValue::False);
        if (!solve_into(col1, 1, {})) {
          out.timed_out = true;
          break;
        }
        ++stats.horizons;
        t0 = Clock::now();
        // s1class atom K :- <S1 number K>, added through the backend (no parsing or grounding).
        {
          const Clingo::SymbolicAtoms atoms = ctl.symbolic_atoms();
          std::vector<Clingo::literal_t> body;
          auto lit = [&](Clingo::Symbol s) {
            auto it = atoms.find(s);
            if (it == atoms.end()) return false;
            body.push_back((*it).literal());
            return true;
          };
          const Clingo::Symbol one = Clingo::Number(1);
          Clingo::Backend backend = ctl.backend();
          for (std::size_t k = 0; k < col1.candidates.size(); ++k) {
            const Candidate& c = col1.candidates[k];
            class_keys.push_back(candidate_key(c.action, c.next));
            body.clear();
            bool ok = lit(Clingo::Function("do", {Clingo::Number(0), Clingo::Id(std::string(htsl::to_string(c.action)).c_str()), Clingo::Number(0)}));
            const std::size_t nc = c.next.lane.size();
            for (std::size_t i = 0; ok && i < nc; ++i)
              ok = lit(Clingo::Function("on", {Clingo::Number(static_cast<int>(i)), Clingo::Number(c.next.lane[i]), one}));
            for (std::size_t i = 0; ok && i < nc; ++i)
              for (std::size_t j = i + 1; ok && j < nc; ++j)
                if (prog.moves[i] || prog.moves[j])
                  ok = lit(Clingo::Function("d", {Clingo::Number(static_cast<int>(i)), Clingo::Number(static_cast<int>(j)),
                                                  Clingo::Number(c.next.d(i, j)), one}));
            // A class whose atoms are not all there (cannot happen for an enumerated S1) is just never excluded.
            if (!ok) {
              class_lits.push_back(0);
              continue;
            }
            const Clingo::atom_t a = backend.add_atom();
            backend.rule(false, {&a, 1}, Clingo::LiteralSpan{body.data(), body.size()});
            class_lits.push_back(static_cast<Clingo::literal_t>(a));
          }
        }
        ctl.assign_external(goal_on, Clingo::TruthValue::True);
        stats.ground_ms += ms_since(t0);
        if (col1.candidates.empty()) break;  // no safe successor at all
      }

      std::vector<Clingo::literal_t> assumptions;
      for (std::size_t k = 0; k < class_keys.size(); ++k) {
        const auto it = col.index.find(class_keys[k]);
        if (it == col.index.end()) continue;
        const double bound = params.w1 * -static_cast<double>(n) + params.w2 * max_pref;
        if (bound <= col.candidates[it->second].utility)
          assumptions.push_back(class_lits[k] != 0 ? -class_lits[k] : 0);
      }
      if (!class_keys.empty() && assumptions.size() == class_keys.size()) break;  // nothing can improve
      if (!solve_into(col, n, assumptions)) {
        out.timed_out = true;
        break;
      }
      ++stats.horizons;
      if (deadline && Clock::now() >= *deadline && n < horizon) {
        out.timed_out = true;
        break;
      }
    }
  } catch (const std::exception& e) {
    throw std::runtime_error(fmt::format("clingo: {}: {}", e.what(), messages));
  }
  stats.models += col.models + col1.models;
  out.candidates = std::move(col.candidates);
  out.one_step = std::move(col1.candidates);
  return out;
}

int select_best(const std::vector<Candidate>& cands) {
  int best = -1;
  for (std::size_t i = 0; i < cands.size(); ++i) {
    if (best < 0 || cands[i].utility > cands[best].utility ||
        (cands[i].utility == cands[best].utility && cands[i].witness.length() < cands[best].witness.length()))
      best = static_cast<int>(i);
  }
  return best;
}

}  // namespace

std::string Reasoner::program_text(const ReasoningProblem& problem) const {
  validate(problem);
  const htsl::FormulaPtr goal = problem.goal ? problem.goal : overtake_all_goal();
  return compile_program(problem, *goal).full_text();
}

ReasoningResult Reasoner::solve(const ReasoningProblem& problem) {
  if (params_.horizon < 1) throw InputError(fmt::format("horizon: must be >= 1, got {}", params_.horizon));
  validate(problem);
  const auto start = Clock::now();
  std::optional<Clock::time_point> deadline;
  if (params_.time_budget > 0.0)
    deadline = start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(params_.time_budget));
  const htsl::FormulaPtr goal = problem.goal ? problem.goal : overtake_all_goal();

  const AspProgram prog = compile_program(problem, *goal);
  std::string key = fmt::format("H{} w{} {}\n", params_.horizon, params_.w1, params_.w2);
  key += prog.full_text();
  if (auto it = impl_->cache.find(key); it != impl_->cache.end()) {
    ReasoningResult hit = it->second;
    hit.stats = ReasoningStats{};
    hit.stats.cache_hit = true;
    return hit;
  }

  ReasoningResult res;
  RunOutcome run = run_clingo(problem, prog, params_, params_.horizon, deadline, impl_->watchdog, res.stats);
  if (!run.candidates.empty()) {
    res.candidates = std::move(run.candidates);
    res.status = run.timed_out ? ReasoningStatus::kTimeout : ReasoningStatus::kGoal;
  } else if (run.timed_out) {
    res.status = ReasoningStatus::kTimeout;
  } else {
    // No scenario reaches the goal within H: the goal-free safe one-step successors.
    res.candidates = std::move(run.one_step);
    res.status = res.candidates.empty() ? ReasoningStatus::kUnsat : ReasoningStatus::kFallback;
  }
  res.selected = select_best(res.candidates);
  if (res.status != ReasoningStatus::kTimeout) {
    if (impl_->cache_order.size() >= Impl::kCacheSize) {
      impl_->cache.erase(impl_->cache_order.front());
      impl_->cache_order.pop_front();
    }
    impl_->cache.emplace(key, res);
    impl_->cache_order.push_back(std::move(key));
  }
  return res;
}

}  // namespace lgl::reasoning
