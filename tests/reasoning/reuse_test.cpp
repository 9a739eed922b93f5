// One Reasoner reused across calls: groundings, learnt and improvement clauses and cached results must not
// leak between problems. Every answer is checked against a fresh Reasoner and the brute-force oracle.
#include <gtest/gtest.h>

#include <algorithm>
#include <deque>
#include <iostream>
#include <map>
#include <random>
#include <set>
#include <tuple>
#include <vector>

#include "lgl/htsl/evaluator.hpp"
#include "lgl/htsl/parser.hpp"
#include "lgl/reasoning/reasoner.hpp"
#include "oracle.hpp"
#include "oracle_check.hpp"
#include "test_util.hpp"

namespace {

using lgl::htsl::Action;
using lgl::reasoning::Candidate;
using lgl::reasoning::Reasoner;
using lgl::reasoning::ReasoningParams;
using lgl::reasoning::ReasoningResult;
using lgl::reasoning::ReasoningStatus;

// A problem together with the weights it is solved with.
struct Instance {
  oracle::Problem problem;
  double w1 = 1.0, w2 = 1.0;
};

ReasoningParams params_for(const Instance& in) {
  ReasoningParams params;
  params.horizon = in.problem.horizon;
  params.time_budget = 0.0;  // exact answers
  params.w1 = in.w1;
  params.w2 = in.w2;
  return params;
}

ReasoningResult solve_with(Reasoner& r, const Instance& in) {
  r.set_params(params_for(in));
  return r.solve(testutil::to_problem(in.problem));
}

ReasoningResult solve_fresh(const Instance& in) {
  Reasoner r(params_for(in));
  return r.solve(testutil::to_problem(in.problem));
}

std::string describe(const Instance& in) {
  std::string s = fmt::format("H {} w1 {} w2 {} prefs {} lanes {} cars", in.problem.horizon, in.w1, in.w2,
                              in.problem.prefs.size(), in.problem.s0.num_lanes);
  for (const auto& c : in.problem.s0.cars) s += fmt::format(" {}", c);
  for (const auto& [car, acts] : in.problem.pred) {
    s += fmt::format(" pred {}:", car);
    for (Action a : acts) s += fmt::format(" {}", lgl::htsl::to_string(a));
  }
  return s;
}

// Checks a result against the oracle (oracle_check.hpp).
void expect_matches_oracle(const Instance& in, const ReasoningResult& res) {
  testutil::expect_matches_oracle(in.problem, res, in.w1, in.w2);
}

// Two results agree on everything that is determined by the problem: status, candidate keys in order,
// lengths, utilities, witnesses (the first in the fixed order, whatever the Reasoner solved before),
// selection. `same_witnesses` false: witness lengths only (a Reasoner with the solver's own order).
void expect_same_answer(const ReasoningResult& a, const ReasoningResult& b, bool same_witnesses = true) {
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.selected, b.selected);
  ASSERT_EQ(a.candidates.size(), b.candidates.size());
  for (std::size_t i = 0; i < a.candidates.size(); ++i) {
    const Candidate& x = a.candidates[i];
    const Candidate& y = b.candidates[i];
    EXPECT_EQ(x.action, y.action) << "candidate " << i;
    EXPECT_EQ(x.next, y.next) << "candidate " << i;
    EXPECT_EQ(x.length, y.length) << "candidate " << i;
    EXPECT_EQ(x.u_pref, y.u_pref) << "candidate " << i;
    EXPECT_DOUBLE_EQ(x.u_effi, y.u_effi) << "candidate " << i;
    EXPECT_DOUBLE_EQ(x.utility, y.utility) << "candidate " << i;
    EXPECT_EQ(x.witness.length(), y.witness.length()) << "candidate " << i;
    EXPECT_EQ(x.witness.cars, y.witness.cars) << "candidate " << i;
    if (same_witnesses) {
      EXPECT_TRUE(x.witness.states == y.witness.states && x.witness.actions == y.witness.actions) << "candidate " << i;
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Shape templates: preferences (0: none, k: Pf k), a fixed prediction for car 1, the horizon. Together
// with the lane and car counts they determine the reasoner's problem shape one to one.
struct Spec {
  int pref = 0;
  int pred = 0;  // 0: none, 1: car 1 does inc_dist then keep, 2: car 1 keeps then cuts right
  int horizon = 4;
};

const Spec kSpecs[] = {{0, 0, 4}, {3, 0, 5}, {1, 1, 4}, {5, 0, 3}, {0, 2, 3}, {4, 0, 1}, {2, 0, 4}};
constexpr int kSpecCount = sizeof(kSpecs) / sizeof(kSpecs[0]);

// A random snapshot with exactly `lanes` lanes and (if cars > 0) exactly `cars` cars, ego included.
lgl::htsl::Scenario snapshot_with(std::mt19937_64& rng, int lanes, int cars) {
  for (;;) {
    auto s = testutil::random_snapshot(rng, 3, lanes, lanes);
    if (cars <= 0 || static_cast<int>(s.cars.size()) == cars) return s;
  }
}

oracle::Problem problem_for(const Spec& spec, lgl::htsl::Scenario s0) {
  oracle::Problem p;
  p.s0 = std::move(s0);
  p.goal_phi = testutil::default_phi();
  if (spec.pref > 0) p.prefs = testutil::paper_preference(spec.pref);
  p.horizon = spec.horizon;
  if (spec.pred == 1 && p.s0.cars.size() > 1) p.pred[p.s0.cars[1]] = {Action::kIncDist, Action::kKeep};
  if (spec.pred == 2 && p.s0.cars.size() > 1) p.pred[p.s0.cars[1]] = {Action::kKeep, Action::kCutRight};
  return p;
}

using ShapeKey = std::tuple<int, int, int>;  // spec, lanes, cars

// A long seeded sequence in one Reasoner: shapes interleaved and repeated (same shape with a new S0, other
// car counts, with and without preferences and predictions), exact repeats (cache hits), repeats with
// other weights, and more shapes than the 16 kept, so shapes are evicted and come back. Each answer must
// equal a fresh Reasoner's and the oracle's. The test also follows the shape LRU: a shape among the last
// 16 used costs no grounding, any other one is grounded.
TEST(ReasonerReuse, LongMixedSequenceMatchesFreshAndOracle) {
  std::mt19937_64 rng(20261213);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Reasoner shared;
  std::vector<std::pair<ShapeKey, Instance>> history;
  std::deque<ShapeKey> lru;  // model of the reasoner's resident shapes, most recent last
  std::map<ShapeKey, std::set<std::tuple<double, double, std::vector<int>, std::vector<std::int8_t>>>> solved;
  int warm = 0, grounded = 0, regrounded = 0, hits = 0, reweighted = 0;
  std::set<ShapeKey> seen;
  std::map<ReasoningStatus, int> statuses;
  std::set<int> car_counts;
  const int kProblems = 400;
  for (int i = 0; i < kProblems; ++i) {
    const double r = unit(rng);
    ShapeKey key;
    Instance in;
    in.w2 = unit(rng) < 0.5 ? 1.0 : 3.0;
    in.w1 = unit(rng) < 0.2 ? 2.0 : 1.0;
    const std::size_t recent = std::min<std::size_t>(history.size(), 10);
    const auto pick_recent = [&]() -> const std::pair<ShapeKey, Instance>& {
      return history[history.size() - 1 - std::uniform_int_distribution<std::size_t>(0, recent - 1)(rng)];
    };
    if (recent > 0 && r < 0.15) {  // exact repeat of a recent problem
      std::tie(key, in) = pick_recent();
    } else if (recent > 0 && r < 0.25) {  // recent problem, other weights
      const auto& [k, old] = pick_recent();
      key = k;
      const double w1 = in.w1, w2 = in.w2;
      in = old;
      if (w1 == in.w1 && w2 == in.w2) {
        in.w2 = in.w2 == 1.0 ? 3.0 : 1.0;
      } else {
        in.w1 = w1;
        in.w2 = w2;
      }
      ++reweighted;
    } else if (recent > 0 && r < 0.65) {  // a recent shape with a new snapshot
      key = pick_recent().first;
      const auto [spec, lanes, cars] = key;
      in.problem = problem_for(kSpecs[spec], snapshot_with(rng, lanes, cars));
    } else {  // any shape
      const int spec = std::uniform_int_distribution<int>(0, kSpecCount - 1)(rng);
      const int lanes = std::uniform_int_distribution<int>(2, 3)(rng);
      in.problem = problem_for(kSpecs[spec], snapshot_with(rng, lanes, 0));
      key = {spec, lanes, static_cast<int>(in.problem.s0.cars.size())};
    }
    history.emplace_back(key, in);
    SCOPED_TRACE(::testing::Message() << "problem " << i << ": " << describe(in));

    const ReasoningResult res = solve_with(shared, in);
    const auto lru_it = std::find(lru.begin(), lru.end(), key);
    const bool resident = lru_it != lru.end();
    if (resident) {
      EXPECT_EQ(res.stats.ground_ms, 0.0) << "a shape among the last 16 used was grounded again";
      lru.erase(lru_it);
      ++warm;
    } else {
      EXPECT_GT(res.stats.ground_ms, 0.0) << "a new or evicted shape was not grounded";
      ++grounded;
      regrounded += seen.count(key) > 0;
      solved[key].clear();  // the results of an evicted shape are gone with it
      if (lru.size() == 16) {
        solved.erase(lru.front());
        lru.pop_front();
      }
    }
    lru.push_back(key);
    seen.insert(key);
    const auto& s0 = in.problem.s0.states.at(0);
    const auto result_key = std::make_tuple(in.w1, in.w2, s0.lane, s0.dist);
    if (res.stats.cache_hit) {
      ++hits;
      EXPECT_TRUE(solved[key].count(result_key)) << "cache hit for a problem not solved before in this shape";
    }
    if (i > 0 && history[i - 1].first == key && res.status != ReasoningStatus::kTimeout) {
      const Instance& prev = history[i - 1].second;
      const auto& p0 = prev.problem.s0.states.at(0);
      if (prev.w1 == in.w1 && prev.w2 == in.w2 && p0 == s0) {
        EXPECT_TRUE(res.stats.cache_hit) << "immediate repeat";
      }
    }
    solved[key].insert(result_key);
    statuses[res.status]++;
    car_counts.insert(static_cast<int>(in.problem.s0.cars.size()));

    expect_matches_oracle(in, res);
    expect_same_answer(res, solve_fresh(in));
    if (HasFailure()) break;
  }
  // The sequence exercised what it is meant to exercise.
  std::cout << "warm " << warm << " grounded " << grounded << " regrounded " << regrounded << " hits " << hits
            << " reweighted " << reweighted << " goal " << statuses[ReasoningStatus::kGoal] << " fallback "
            << statuses[ReasoningStatus::kFallback] << " unsat " << statuses[ReasoningStatus::kUnsat] << " shapes "
            << seen.size() << "\n";
  EXPECT_GT(warm, 40);
  EXPECT_GT(grounded, 16);
  EXPECT_GT(regrounded, 3);
  EXPECT_GT(hits, 5);
  EXPECT_GT(reweighted, 5);
  EXPECT_GT(statuses[ReasoningStatus::kGoal], 30);
  EXPECT_GT(statuses[ReasoningStatus::kFallback], 5);
  EXPECT_GE(car_counts.size(), 3u);
}

// Builds 20 pairwise different shapes of the same snapshot (horizon 1..5 x four preference sets).
std::vector<Instance> distinct_shapes(const lgl::htsl::Scenario& s0) {
  std::vector<Instance> out;
  for (int pref : {0, 3, 4, 5})
    for (int h = 1; h <= 5; ++h) {
      Instance in;
      in.problem = problem_for(Spec{pref, 0, h}, s0);
      out.push_back(in);
    }
  return out;
}

// More than 16 shapes in one Reasoner: the least recently used is evicted, coming back to it grounds it
// again and gives the right answer (for the snapshot solved before and for a new one); a shape touched
// within the last 16 stays (no grounding, its cached result is still there).
TEST(ReasonerReuse, EvictedShapeComesBackCorrect) {
  std::mt19937_64 rng(4242);
  const auto s0 = snapshot_with(rng, 3, 4);
  const auto s0b = snapshot_with(rng, 3, 4);
  ASSERT_FALSE(s0.states[0] == s0b.states[0]);
  Instance a;  // the shape that is evicted
  a.problem = problem_for(Spec{1, 1, 4}, s0);
  a.w2 = 3.0;
  Instance a2 = a;
  a2.problem = problem_for(Spec{1, 1, 4}, s0b);
  const auto others = distinct_shapes(s0);

  Reasoner r;
  const ReasoningResult first = solve_with(r, a);
  EXPECT_GT(first.stats.ground_ms, 0.0);
  expect_matches_oracle(a, first);
  // 15 other shapes: `a` is still one of the last 16.
  for (int k = 0; k < 15; ++k) {
    const auto res = solve_with(r, others[k]);
    EXPECT_GT(res.stats.ground_ms, 0.0) << "shape " << k;
  }
  const ReasoningResult kept = solve_with(r, a);
  EXPECT_EQ(kept.stats.ground_ms, 0.0);
  EXPECT_TRUE(kept.stats.cache_hit);
  expect_same_answer(kept, first, true);
  // A 17th shape evicts the least recently used one (others[0]), not `a`, which was just used.
  EXPECT_GT(solve_with(r, others[15]).stats.ground_ms, 0.0);
  const ReasoningResult kept2 = solve_with(r, a);
  EXPECT_EQ(kept2.stats.ground_ms, 0.0);
  EXPECT_TRUE(kept2.stats.cache_hit);
  EXPECT_GT(solve_with(r, others[0]).stats.ground_ms, 0.0) << "others[0] should have been evicted";
  // Resident now: others[2..15], a, others[0]. These 16 shapes are each grounded (each was evicted before
  // it comes), and the last one evicts `a` with its results.
  const int order[] = {16, 17, 18, 19, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12};
  for (int k : order) {
    SCOPED_TRACE(::testing::Message() << "shape " << k);
    const auto res = solve_with(r, others[k]);
    EXPECT_GT(res.stats.ground_ms, 0.0);
    expect_matches_oracle(others[k], res);
  }
  const ReasoningResult back = solve_with(r, a);
  EXPECT_GT(back.stats.ground_ms, 0.0) << "the evicted shape was not grounded again";
  EXPECT_FALSE(back.stats.cache_hit);
  expect_matches_oracle(a, back);
  expect_same_answer(back, first);
  const ReasoningResult back_b = solve_with(r, a2);
  EXPECT_EQ(back_b.stats.ground_ms, 0.0);
  EXPECT_FALSE(back_b.stats.cache_hit);
  expect_matches_oracle(a2, back_b);
  expect_same_answer(back_b, solve_fresh(a2));
}

// prepare() grounds without solving: the following solve() pays no grounding, is no cache hit, and gives
// what a cold solve() gives; a cold solve() reports its grounding.
TEST(ReasonerReuse, PrepareThenSolveEqualsColdSolve) {
  std::mt19937_64 rng(99);
  int checked = 0;
  for (int i = 0; i < 12; ++i) {
    const Spec& spec = kSpecs[i % kSpecCount];
    Instance in;
    in.problem = problem_for(spec, snapshot_with(rng, 2 + i % 2, 2 + i % 3));
    in.w2 = i % 2 ? 3.0 : 1.0;
    SCOPED_TRACE(::testing::Message() << "instance " << i << ": " << describe(in));
    Reasoner cold(params_for(in));
    const ReasoningResult c = cold.solve(testutil::to_problem(in.problem));
    EXPECT_GT(c.stats.ground_ms, 0.0);
    EXPECT_FALSE(c.stats.cache_hit);

    Reasoner warm(params_for(in));
    warm.prepare(testutil::to_problem(in.problem));
    warm.prepare(testutil::to_problem(in.problem));  // a second prepare is a no-op
    const ReasoningResult w = warm.solve(testutil::to_problem(in.problem));
    EXPECT_EQ(w.stats.ground_ms, 0.0);
    EXPECT_FALSE(w.stats.cache_hit);
    EXPECT_GE(w.stats.solves, 1);
    expect_same_answer(w, c);
    expect_matches_oracle(in, w);

    // prepare() with one snapshot serves another snapshot of the same shape.
    Instance other = in;
    const int cars = static_cast<int>(in.problem.s0.cars.size());
    other.problem = problem_for(spec, snapshot_with(rng, in.problem.s0.num_lanes, cars));
    Reasoner warm2(params_for(other));
    warm2.prepare(testutil::to_problem(in.problem));
    const ReasoningResult w2 = warm2.solve(testutil::to_problem(other.problem));
    EXPECT_EQ(w2.stats.ground_ms, 0.0);
    expect_matches_oracle(other, w2);
    checked += static_cast<int>(w.candidates.size() + w2.candidates.size());
  }
  EXPECT_GT(checked, 0);
}

// The same problem twice: the second call is a cache hit with identical candidates (witnesses included);
// a different snapshot of the same shape is not.
TEST(ReasonerReuse, SameProblemTwiceIsCacheHit) {
  std::mt19937_64 rng(7);
  int nonempty = 0;
  for (int i = 0; i < 8; ++i) {
    Instance in;
    in.problem = problem_for(kSpecs[i % kSpecCount], snapshot_with(rng, 3, 3 + i % 2));
    Instance other = in;
    do {
      other.problem = problem_for(kSpecs[i % kSpecCount], snapshot_with(rng, 3, 3 + i % 2));
    } while (other.problem.s0.states[0] == in.problem.s0.states[0]);
    SCOPED_TRACE(::testing::Message() << "instance " << i << ": " << describe(in));
    Reasoner r;
    const ReasoningResult a = solve_with(r, in);
    const ReasoningResult b = solve_with(r, in);
    EXPECT_FALSE(a.stats.cache_hit);
    EXPECT_TRUE(b.stats.cache_hit);
    EXPECT_EQ(b.stats.solves, 0);
    EXPECT_EQ(b.stats.ground_ms, 0.0);
    expect_same_answer(a, b, true);
    const ReasoningResult c = solve_with(r, other);
    EXPECT_FALSE(c.stats.cache_hit);
    expect_matches_oracle(other, c);
    const ReasoningResult d = solve_with(r, in);  // still cached after another snapshot
    EXPECT_TRUE(d.stats.cache_hit);
    expect_same_answer(a, d, true);
    nonempty += !a.candidates.empty();
  }
  EXPECT_GT(nonempty, 0);
}

// Weights are part of the result key: set_params() between calls of the same problem changes the utilities
// as the oracle says, and going back to the first weights gives the first answer again.
TEST(ReasonerReuse, ChangedWeightsChangeUtilities) {
  std::mt19937_64 rng(31337);
  int changed = 0;
  for (int i = 0; i < 10; ++i) {
    Instance in;
    in.problem = problem_for(Spec{i % 2 ? 3 : 4, 0, 5}, snapshot_with(rng, 3, 2 + i % 3));
    SCOPED_TRACE(::testing::Message() << "instance " << i << ": " << describe(in));
    Reasoner r;
    const ReasoningResult base = solve_with(r, in);
    expect_matches_oracle(in, base);
    for (auto [w1, w2] : {std::pair{1.0, 3.0}, std::pair{2.0, 3.0}, std::pair{0.5, 1.0}}) {
      Instance re = in;
      re.w1 = w1;
      re.w2 = w2;
      SCOPED_TRACE(::testing::Message() << "w1 " << w1 << " w2 " << w2);
      const ReasoningResult res = solve_with(r, re);
      EXPECT_FALSE(res.stats.cache_hit);
      expect_matches_oracle(re, res);
      expect_same_answer(res, solve_fresh(re));
      // Utilities always move with w1; what matters is that the best scenario itself can change.
      for (std::size_t k = 0; k < std::min(res.candidates.size(), base.candidates.size()); ++k)
        changed += res.candidates[k].witness.length() != base.candidates[k].witness.length();
    }
    const ReasoningResult again = solve_with(r, in);
    EXPECT_TRUE(again.stats.cache_hit);
    expect_same_answer(again, base, true);
  }
  EXPECT_GT(changed, 0);
}

// The result cache is keyed by the shape (car *numbers*) and S0's classes, not by the car ids: a problem
// whose cars carry other ids but have the same lanes and classes as an earlier one must still get
// witnesses that name its own cars (an earlier version returned the earlier problem's ids).
TEST(ReasonerReuse, CacheHitWithRenamedCarsNamesTheNewCars) {
  std::mt19937_64 rng(5);
  Instance in;
  in.problem = problem_for(Spec{1, 1, 4}, snapshot_with(rng, 3, 3));
  Instance renamed = in;
  for (std::size_t i = 1; i < renamed.problem.s0.cars.size(); ++i) renamed.problem.s0.cars[i] = fmt::format("x{}", i);
  renamed.problem = problem_for(Spec{1, 1, 4}, renamed.problem.s0);  // the prediction now names x1
  Reasoner r;
  const ReasoningResult a = solve_with(r, in);
  ASSERT_FALSE(a.candidates.empty());
  const ReasoningResult b = solve_with(r, renamed);
  EXPECT_TRUE(b.stats.cache_hit);  // the path under test: the snapshot's classes are the same
  expect_matches_oracle(renamed, b);  // checks witness.cars == renamed ids
  expect_same_answer(b, solve_fresh(renamed));
}

// A call whose compile inputs were seen before reuses their program without compiling. The inputs include
// the indices of the cars a formula names: the same snapshot with two cars' ids swapped makes the
// preference about car `a` speak of the other car, and must not get the first program.
TEST(ReasonerReuse, NamedCarsSelectTheProgram) {
  int differing = 0;
  for (std::uint64_t seed = 1; seed <= 12; ++seed) {
    std::mt19937_64 rng(seed);
    Instance in;
    in.problem = problem_for(Spec{0, 0, 4}, snapshot_with(rng, 3, 3));
    in.problem.s0.cars = {"ego", "a", "b"};
    in.problem.prefs = lgl::htsl::parse_preferences("2 : F (dist(a, ego, 0) | dist(a, ego, -1))", "test");
    Instance swapped = in;
    swapped.problem.s0.cars = {"ego", "b", "a"};
    Reasoner r;
    for (const Instance* x : {&in, &swapped, &in}) {
      const ReasoningResult res = solve_with(r, *x);
      expect_matches_oracle(*x, res);
      expect_same_answer(res, solve_fresh(*x));
    }
    const ReasoningResult a = solve_fresh(in), b = solve_fresh(swapped);
    bool same = a.candidates.size() == b.candidates.size();
    for (std::size_t i = 0; same && i < a.candidates.size(); ++i) same = a.candidates[i].utility == b.candidates[i].utility;
    differing += !same;
  }
  EXPECT_GT(differing, 0);  // else the swap could not tell the programs apart
}

// Interrupted calls leave no trace: on big problems (ego + up to 8 cars, 4 lanes, H = 12, Pf1..Pf5) calls
// whose 0.1 ms solving budget runs out (the first one also grounds, which the budget does not cover) report kTimeout with
// candidates consistent with the exact answer (a subset, lengths and utilities not better than exact);
// they are not cached, and the following call without a budget gives exactly what a fresh Reasoner gives.
TEST(ReasonerReuse, InterruptedCallsLeaveNoTrace) {
  std::vector<lgl::htsl::Preference> prefs;
  for (int k = 1; k <= 5; ++k)
    for (auto& p : testutil::paper_preference(k)) prefs.push_back(p);
  std::mt19937_64 rng(2026);
  int interrupted_solves = 0;
  for (int i = 0; i < 6; ++i) {
    lgl::reasoning::ReasoningProblem p;
    do {
      p.snapshot = testutil::random_snapshot(rng, 8, 4, 4);
    } while (p.snapshot.cars.size() < 7);
    p.preferences = prefs;
    lgl::reasoning::ReasoningProblem q = p;  // another snapshot of the same shape
    do {
      q.snapshot = testutil::random_snapshot(rng, 8, 4, 4);
    } while (q.snapshot.cars.size() != p.snapshot.cars.size());
    SCOPED_TRACE(::testing::Message() << "instance " << i << ", " << p.snapshot.cars.size() << " cars");
    ReasoningParams exact_params;
    exact_params.time_budget = 0.0;
    const ReasoningResult exact = Reasoner(exact_params).solve(p);
    ReasoningParams tight = exact_params;
    tight.time_budget = 1e-4;  // far below any solve of these problems (>= 1 ms here)
    Reasoner r(tight);
    bool completed = false;
    for (int call = 0; call < 2; ++call) {  // call 0 grounds (not counted in the budget), call 1 reuses it
      const ReasoningResult t = r.solve(p);
      EXPECT_EQ(t.stats.ground_ms > 0.0, call == 0);
      if (t.status != ReasoningStatus::kTimeout) {  // a fast solve: exact, and cached
        completed = true;
        continue;
      }
      ++interrupted_solves;
      for (const Candidate& c : t.candidates) {
        const auto it = std::find_if(exact.candidates.begin(), exact.candidates.end(), [&](const Candidate& e) {
          return e.action == c.action && e.next == c.next;
        });
        ASSERT_NE(it, exact.candidates.end()) << "a timed-out call returned a candidate the exact answer lacks";
        EXPECT_GE(c.length, it->length);
        EXPECT_LE(c.utility, it->utility);
      }
    }
    r.set_params(exact_params);
    const ReasoningResult full = r.solve(p);
    EXPECT_EQ(full.stats.cache_hit, completed);  // only complete answers are cached
    EXPECT_EQ(full.stats.ground_ms, 0.0);
    expect_same_answer(full, exact);
    expect_same_answer(r.solve(q), Reasoner(exact_params).solve(q));
  }
  std::cout << "interrupted solves " << interrupted_solves << " of 12\n";
  EXPECT_GT(interrupted_solves, 0);  // the 0.1 ms budget did cut calls short
}

// A realistic scene as the benchmark draws them: ego + up to 8 cars on 4 lanes, within 150 m ahead.
lgl::htsl::Scenario realistic_scene(std::mt19937_64& rng, int others) {
  std::uniform_int_distribution<int> lane_d(0, 3);
  std::uniform_real_distribution<double> s_d(-30.0, 150.0), v_d(18.0, 32.0), ev_d(22.0, 30.0);
  std::vector<lgl::htsl::Car> cars{{"ego", lane_d(rng), 0.0, ev_d(rng), 5.0}};
  for (int i = 0; i < 3 * others; ++i) {
    lgl::htsl::Car c{fmt::format("v{}", i), lane_d(rng), s_d(rng), v_d(rng), 5.0};
    bool overlap = false;
    for (const auto& o : cars) overlap = overlap || (o.lane == c.lane && std::abs(o.s - c.s) < 8.0);
    if (!overlap) cars.push_back(c);
  }
  auto sel = lgl::htsl::select_cars(cars, 4);
  if (static_cast<int>(sel.size()) > others + 1) sel.resize(others + 1);
  return lgl::htsl::make_snapshot(sel, 4, lgl::htsl::RssParams{});
}

// The witness of every class is the first of its equally good scenarios in the fixed search order, whatever
// the Reasoner solved before (spec: "the first in a fixed deterministic order"), also on scenes too large
// for the oracle (H = 12, up to 8 other cars): a Reasoner that first solved five other snapshots of the
// shape returns exactly what a fresh one returns. With the order before session 13 (a level per step, clasp's
// activity within a step; no plan order with preferences), 80 % of such results differed in some witness
// (scratch probe, docs/reasoning-performance.md).
TEST(ReasonerReuse, WitnessesDoNotDependOnEarlierCalls) {
  std::mt19937_64 rng(2026);
  for (const bool prefs : {false, true}) {
    ReasoningParams params;
    params.time_budget = 0.0;
    Reasoner kept(params);
    int classes = 0;
    for (int scene = 0; scene < 6; ++scene) {
      const int others = std::uniform_int_distribution<int>(4, 8)(rng);
      std::vector<lgl::reasoning::ReasoningProblem> problems;
      while (problems.size() < 6) {  // six snapshots of one shape (the same number of selected cars)
        lgl::reasoning::ReasoningProblem p;
        p.snapshot = realistic_scene(rng, others);
        if (!problems.empty() && p.snapshot.cars.size() != problems[0].snapshot.cars.size()) continue;
        if (prefs)
          for (int k = 1; k <= 5; ++k)
            for (auto& pf : testutil::paper_preference(k)) p.preferences.push_back(pf);
        problems.push_back(std::move(p));
      }
      for (std::size_t i = 1; i < problems.size(); ++i) kept.solve(problems[i]);
      const ReasoningResult after = kept.solve(problems[0]);
      EXPECT_FALSE(after.stats.cache_hit);
      const ReasoningResult fresh = Reasoner(params).solve(problems[0]);
      SCOPED_TRACE(::testing::Message() << "prefs " << prefs << " scene " << scene);
      expect_same_answer(after, fresh);
      classes += static_cast<int>(fresh.candidates.size());
    }
    EXPECT_GT(classes, 30);  // enough classes to tell the orders apart
  }
}

// fixed_witness_order false (the solver's own order with preferences, as the LGL agent runs it): the same
// answer as the fixed order except for which equally good witness is returned, and that one is still a
// shortest among the equally good scenarios (oracle).
TEST(ReasonerReuse, SolverOrderGivesTheSameAnswers) {
  std::mt19937_64 rng(77);
  ReasoningParams solver_order;
  solver_order.time_budget = 0.0;
  solver_order.fixed_witness_order = false;
  Reasoner kept(solver_order);
  int checked = 0;
  for (int i = 0; i < 40; ++i) {
    Instance in;
    in.problem = problem_for(kSpecs[1 + i % (kSpecCount - 1)], snapshot_with(rng, 2 + i % 3, 0));
    solver_order.horizon = in.problem.horizon;
    kept.set_params(solver_order);
    const ReasoningResult res = kept.solve(testutil::to_problem(in.problem));
    SCOPED_TRACE(describe(in));
    testutil::expect_matches_oracle(in.problem, res, in.w1, in.w2, /*witness_order=*/false);
    expect_same_answer(res, solve_fresh(in), /*same_witnesses=*/false);
    checked += static_cast<int>(res.candidates.size());
    if (HasFailure()) break;
  }
  EXPECT_GT(checked, 40);
}

// Regression (probabilistic: the unfixed reasoner failed ~2 in 1000 trials on this machine): the watchdog
// can call clingo_control_interrupt after the solve has returned but before disarm(); clingo
// then interrupts "the following solve call right at the beginning" (clingo.h), i.e. the next call of that
// shape, even one without a budget, which returns kTimeout with no model. A staircase keeps the budget at
// the completion time of the first call so that the deadline often falls into that window.
TEST(ReasonerReuse, LateWatchdogInterruptDoesNotLeakIntoTheNextCall) {
  std::mt19937_64 rng(11);
  Instance a, b;
  a.problem = problem_for(Spec{5, 0, 8}, snapshot_with(rng, 3, 4));
  b.problem = problem_for(Spec{5, 0, 8}, snapshot_with(rng, 3, 4));
  Reasoner r(params_for(a));
  r.prepare(testutil::to_problem(a.problem));
  double budget = 0.0;
  for (int i = 0; i < 5; ++i) {  // the solve time of `a` (distinct w2: no cache hit)
    Instance warm = a;
    warm.w2 = 1.0 + 1e-9 * (i + 1);
    budget = std::max(budget, solve_with(r, warm).stats.solve_ms * 1e-3);
  }
  int leaked = 0, timed_out = 0;
  for (int i = 0; i < 3000; ++i) {
    ReasoningParams pa = params_for(a);
    pa.w2 = 1.0 + 1e-6 + 1e-12 * i;  // a new result key each time
    pa.time_budget = budget;
    r.set_params(pa);
    const ReasoningResult ra = r.solve(testutil::to_problem(a.problem));
    const bool timeout = ra.status == ReasoningStatus::kTimeout;
    timed_out += timeout;
    budget += timeout ? 2e-6 : -2e-6;  // staircase around the completion time
    ReasoningParams pb = params_for(b);  // no budget
    pb.w2 = pa.w2;
    r.set_params(pb);
    const ReasoningResult rb = r.solve(testutil::to_problem(b.problem));
    if (rb.status == ReasoningStatus::kTimeout) {
      ++leaked;
      ADD_FAILURE() << "trial " << i << ": a call without budget timed out (" << rb.stats.models
                    << " models) after a call with budget " << budget * 1e3 << " ms that ended "
                    << lgl::reasoning::to_string(ra.status);
    }
  }
  EXPECT_GT(timed_out, 0);  // the budget did hover around the completion time
  EXPECT_EQ(leaked, 0);
}

}  // namespace
