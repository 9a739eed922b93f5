// Differential test: the clingo reasoner against the brute-force oracle on seeded random instances.
#include <gtest/gtest.h>

#include <iostream>
#include <numeric>
#include <random>

#include "lgl/htsl/evaluator.hpp"
#include "lgl/htsl/parser.hpp"
#include "lgl/reasoning/reasoner.hpp"
#include "lgl/util/error.hpp"
#include "oracle.hpp"
#include "oracle_check.hpp"
#include "test_util.hpp"

namespace {

using lgl::htsl::Action;
using lgl::reasoning::ReasoningStatus;

struct Config {
  int pref = 0;  // 0: none, 1..5: Pf k
  double w2 = 1.0;
  const char* extra = nullptr;  // instead of Pf k: this preference text
  double w1 = 1.0;
};

oracle::Problem random_problem(std::mt19937_64& rng, const Config& cfg) {
  oracle::Problem p;
  p.s0 = testutil::random_snapshot(rng, 5);
  p.goal_phi = testutil::default_phi();
  if (cfg.pref > 0) p.prefs = testutil::paper_preference(cfg.pref);
  if (cfg.extra) p.prefs = lgl::htsl::parse_preferences(cfg.extra, "extra");
  p.horizon = std::uniform_int_distribution<int>(1, 8)(rng);
  if (p.s0.cars.size() > 1 && std::uniform_real_distribution<double>(0, 1)(rng) < 0.25) {
    const int car = std::uniform_int_distribution<int>(1, static_cast<int>(p.s0.cars.size()) - 1)(rng);
    const int len = std::uniform_int_distribution<int>(1, 3)(rng);
    std::vector<Action> acts;
    for (int i = 0; i < len; ++i) acts.push_back(lgl::htsl::kAllActions[std::uniform_int_distribution<int>(0, 4)(rng)]);
    p.pred[p.s0.cars[car]] = acts;
  }
  return p;
}

// Runs one instance; returns the number of candidates checked. `early_stops` (optional) counts the calls
// whose goal search stopped early (stats.early_stop), `ruled_out` those that stopped early or ruled out
// lengths (stats.lengths_ruled_out).
std::size_t check_instance(std::uint64_t seed, const Config& cfg, const oracle::Problem& p, int* early_stops = nullptr,
                           int* ruled_out = nullptr) {
  lgl::reasoning::ReasoningParams params;
  params.horizon = p.horizon;
  params.time_budget = 0.0;  // no budget: exact answers
  params.w1 = cfg.w1;
  params.w2 = cfg.w2;
  lgl::reasoning::Reasoner reasoner(params);
  const lgl::reasoning::ReasoningProblem rp = testutil::to_problem(p);
  const auto res = reasoner.solve(rp);
  SCOPED_TRACE(::testing::Message() << "seed " << seed << " pref " << cfg.pref << " H " << p.horizon << "\n"
                                    << reasoner.program_text(rp).substr(0, 400));

  testutil::expect_matches_oracle(p, res, params.w1, params.w2);
  if (early_stops != nullptr && res.stats.early_stop) ++*early_stops;
  if (ruled_out != nullptr && (res.stats.early_stop || res.stats.lengths_ruled_out > 0)) ++*ruled_out;
  return res.candidates.size();
}

std::size_t run_instance(std::uint64_t seed, const Config& cfg, int* early_stops = nullptr, int* ruled_out = nullptr) {
  std::mt19937_64 rng(seed);
  return check_instance(seed, cfg, random_problem(rng, cfg), early_stops, ruled_out);
}

// 6 configurations (no preference, Pf1..Pf5) x 60 seeds = 360 instances; w2 alternates 1 and 3 so that
// longer scenarios sometimes earn more.
class Differential : public ::testing::TestWithParam<int> {};

TEST_P(Differential, MatchesOracle) {
  const int pref = GetParam();
  std::size_t total = 0;
  for (int i = 0; i < 60; ++i) {
    const Config cfg{pref, i % 2 == 0 ? 1.0 : 3.0};
    total += run_instance(1000003ULL * (pref + 1) + static_cast<std::uint64_t>(i), cfg);
    if (HasFailure()) break;
  }
  EXPECT_GT(total, 0u);  // the instances are not all trivially empty
}

INSTANTIATE_TEST_SUITE_P(PrefNoneAndPf1to5, Differential, ::testing::Values(0, 1, 2, 3, 4, 5));

// Two other cars with predicted actions, so that pairs in which both cars move (the both-moving rules) meet the
// oracle, with predictions from empty to past H (review 20: forbidding two cars to move the same way passed
// every other differential test). 40 instances each without preference and with Pf5.
class DifferentialTwoMovers : public ::testing::TestWithParam<int> {};

TEST_P(DifferentialTwoMovers, MatchesOracle) {
  const int pref = GetParam();
  std::size_t total = 0;
  int both_move = 0;
  for (int i = 0; i < 40; ++i) {
    const std::uint64_t seed = 7000003ULL * (pref + 1) + static_cast<std::uint64_t>(i);
    std::mt19937_64 rng(seed);
    const Config cfg{pref, 1.0};
    oracle::Problem p = random_problem(rng, cfg);
    // at most 3 other cars and H <= 5: with two movers the oracle's successors multiply over the varying pairs
    p.s0 = testutil::random_snapshot(rng, 3);
    p.horizon = std::min(p.horizon, 5);
    p.pred.clear();
    const int others = static_cast<int>(p.s0.cars.size()) - 1;
    if (others < 2) continue;
    std::vector<int> cars(static_cast<std::size_t>(others));
    std::iota(cars.begin(), cars.end(), 1);
    std::shuffle(cars.begin(), cars.end(), rng);
    int movers = 0;
    for (int k = 0; k < 2; ++k) {
      const int len = std::uniform_int_distribution<int>(0, p.horizon + 2)(rng);
      std::vector<Action> acts;
      bool moves = false;
      for (int t = 0; t < len; ++t) {
        // mostly inc_dist / dec_dist, the actions that make a car's pairs vary
        const int a = std::uniform_int_distribution<int>(0, 6)(rng);
        acts.push_back(a <= 1 ? Action::kIncDist : a <= 3 ? Action::kDecDist : lgl::htsl::kAllActions[a - 4]);
        moves = moves || (t < p.horizon && (acts.back() == Action::kIncDist || acts.back() == Action::kDecDist));
      }
      movers += moves;
      p.pred[p.s0.cars[static_cast<std::size_t>(cars[static_cast<std::size_t>(k)])]] = acts;
    }
    both_move += movers == 2;
    total += check_instance(seed, cfg, p);
    if (HasFailure()) break;
  }
  EXPECT_GT(both_move, 10);  // the case under test occurs
  EXPECT_GT(total, 0u);
}

INSTANTIATE_TEST_SUITE_P(PrefNoneAndPf5, DifferentialTwoMovers, ::testing::Values(0, 5));

// The temporal operators and atoms the paper's preferences do not use (X, U, occurs, G over occurs, a
// distance between two other cars, forall over G), each as a preference, 40 instances apiece.
const char* const kOperatorPrefs[] = {
    "2 : (exists c: c != ego & dist(c, ego, 1)) U on(ego, leftmost)",
    "-2 : X X (exists a: occurs(ego, a) & a != keep)",
    "1 : G (occurs(ego, keep) | on(ego, leftmost))",
    "-1 : exists c1, c2: c1 != ego & c2 != ego & c1 != c2 & dist(c1, c2, 1) & F dist(c1, ego, -1)",
    "1 : forall c: c != ego -> G !(dist(c, ego, 0) & (exists l: on(c, l) & on(ego, l)))",
    "1 : X (occurs(ego, dec_dist) -> X on(ego, rightmost))",
};

class DifferentialOperators : public ::testing::TestWithParam<int> {};

TEST_P(DifferentialOperators, MatchesOracle) {
  const int k = GetParam();
  std::size_t total = 0;
  for (int i = 0; i < 40; ++i) {
    const Config cfg{0, i % 2 == 0 ? 1.0 : 3.0, kOperatorPrefs[k]};
    total += run_instance(5000011ULL * (k + 1) + static_cast<std::uint64_t>(i), cfg);
    if (HasFailure()) break;
  }
  EXPECT_GT(total, 0u);
}

INSTANTIATE_TEST_SUITE_P(XUOccursG, DifferentialOperators, ::testing::Range(0, 6));

// Review 32 (T1, T2): goals other than the default, among them goals true at S0, unreachable ones and
// non-monotone ones (the "not before the last step" rule matters), on roads of 1 to 4 lanes, with and without a
// preference. 7 goals x 24 instances.
const char* const kOtherGoals[] = {
    "on(ego, leftmost)",
    "on(ego, rightmost) & (forall c: c != ego -> (exists d: dist(c, ego, d) & d <= 1))",
    "true",
    "false",
    "exists c: c != ego & dist(c, ego, -2)",
    "!(exists c: c != ego & on(c, leftmost) & dist(c, ego, 0))",
    "(forall c: c != ego -> (exists d: dist(c, ego, d) & d <= 0)) <-> on(ego, leftmost)",
};

class DifferentialGoals : public ::testing::TestWithParam<int> {};

TEST_P(DifferentialGoals, MatchesOracle) {
  const int k = GetParam();
  std::size_t total = 0;
  int one_lane = 0;
  for (int i = 0; i < 24 && !HasFailure(); ++i) {
    const std::uint64_t seed = 7000003ULL * (k + 1) + static_cast<std::uint64_t>(i);
    std::mt19937_64 rng(seed);
    const Config cfg{i % 3 == 1 ? 3 : i % 3 == 2 ? 5 : 0, i % 2 == 0 ? 1.0 : 3.0};
    oracle::Problem p;
    p.s0 = testutil::random_snapshot(rng, 4, /*min_lanes=*/1);
    one_lane += p.s0.num_lanes == 1;
    p.goal_phi = lgl::htsl::parse_formula(kOtherGoals[k], "goal");
    if (cfg.pref > 0) p.prefs = testutil::paper_preference(cfg.pref);
    p.horizon = std::uniform_int_distribution<int>(1, 6)(rng);
    total += check_instance(seed, cfg, p);
  }
  EXPECT_GT(one_lane, 0);  // the case under test occurs
  EXPECT_GT(total, 0u);    // for "false" the fallbacks' candidates
}

INSTANTIATE_TEST_SUITE_P(OtherGoalsOneToFourLanes, DifferentialGoals, ::testing::Range(0, 7));

// Review 32 (T3): logical snapshots the car selection never makes (the JSON `snapshot` input allows them):
// several cars on one lane on one side of the ego, and other cars overlapping (D = 0) on one lane, with
// predictions on some. Cars are placed close together without select_cars. 60 instances.
TEST(DifferentialUnselectedSnapshots, MatchesOracle) {
  std::size_t total = 0;
  int stacked = 0, checked = 0;
  for (int i = 0; i < 60 && !HasFailure(); ++i) {
    const std::uint64_t seed = 8000009ULL + static_cast<std::uint64_t>(i);
    std::mt19937_64 rng(seed);
    const int lanes = std::uniform_int_distribution<int>(1, 3)(rng);
    std::uniform_int_distribution<int> lane_d(0, lanes - 1);
    std::vector<lgl::htsl::Car> cars{{"ego", lane_d(rng), 0.0, 25.0, 5.0}};
    const int others = std::uniform_int_distribution<int>(1, 4)(rng);
    for (int k = 0; k < others; ++k)
      cars.push_back({fmt::format("o{}", k), lane_d(rng), std::uniform_real_distribution<double>(-30.0, 40.0)(rng),
                      std::uniform_real_distribution<double>(18.0, 32.0)(rng), 5.0});
    oracle::Problem p;
    p.s0 = lgl::htsl::make_snapshot(cars, lanes, lgl::htsl::RssParams{});
    for (std::size_t a = 1; a < cars.size(); ++a)
      for (std::size_t b = a + 1; b < cars.size(); ++b)
        stacked += p.s0.states[0].lane[a] == p.s0.states[0].lane[b] &&
                   (p.s0.states[0].d(a, b) == 0 || (p.s0.states[0].d(a, 0) > 0) == (p.s0.states[0].d(b, 0) > 0));
    p.goal_phi = testutil::default_phi();
    const Config cfg{i % 2 == 0 ? 0 : 5, 1.0};
    if (cfg.pref > 0) p.prefs = testutil::paper_preference(cfg.pref);
    p.horizon = std::uniform_int_distribution<int>(1, 6)(rng);
    if (i % 3 == 0) p.pred[p.s0.cars[1]] = {Action::kDecDist, Action::kKeep, Action::kCutRight};
    lgl::reasoning::ReasoningProblem rp = testutil::to_problem(p);
    try {
      lgl::reasoning::validate(rp);
    } catch (const lgl::InputError&) {
      continue;  // e.g. a predicted cut off the road, or an order the sign rule refuses
    }
    total += check_instance(seed, cfg, p);
    ++checked;
  }
  EXPECT_GT(checked, 50);
  EXPECT_GT(stacked, 10);  // the case under test occurs
  EXPECT_GT(total, 0u);
}

// Without preferences and predictions the reasoner skips scenarios that repeat a snapshot (a keep after
// step 0, a cut undone at once) as long as shorter is better (w1 >= 0). With w1 < 0 longer scenarios are
// better and nothing may be skipped; with w1 = 0 all lengths tie and the shortest witness wins.
TEST(DifferentialEfficiencyWeight, NonPositiveW1MatchesOracle) {
  std::size_t total = 0;
  for (int i = 0; i < 60 && !HasFailure(); ++i) {
    Config cfg{0, 1.0};
    cfg.w1 = i % 2 == 0 ? -1.0 : 0.0;
    total += run_instance(9000029ULL + static_cast<std::uint64_t>(i), cfg);
  }
  EXPECT_GT(total, 0u);
}

// The same with a stutter-invariant preference (Pf3, Pf4), whose shapes in the fixed order have the "no keep after
// step 0" rule: it holds only when shorter is better, so it fails if shortest_best is assumed whatever w1 is
// (review 34, T1: a utility 0.1 below the oracle's with w1 = -1, w2 = 0.1).
TEST(DifferentialEfficiencyWeight, NonPositiveW1WithAStutterInvariantPreferenceMatchesOracle) {
  std::size_t total = 0;
  for (int i = 0; i < 60 && !HasFailure(); ++i) {
    Config cfg{3 + i % 2, i % 3 == 0 ? 0.1 : 1.0};
    cfg.w1 = i % 4 < 2 ? -1.0 : 0.0;
    total += run_instance(9100037ULL + static_cast<std::uint64_t>(i), cfg);
  }
  EXPECT_GT(total, 0u);
}

// Without preferences the goal search stops once every safe one-step successor has its shortest
// scenario, without proving that nothing else exists within H. Instances where that happens, against the
// oracle: a stop before every class or its minimal length was found shows as a missing candidate or a
// longer length.
TEST(DifferentialEarlyStop, StoppedSearchesMatchOracle) {
  int stopped = 0;
  std::size_t total = 0;
  for (int i = 0; i < 80 && !HasFailure(); ++i) total += run_instance(7000003ULL + static_cast<std::uint64_t>(i), Config{0, 1.0}, &stopped);
  EXPECT_GT(total, 0u);
  EXPECT_GE(stopped, 20) << "too few instances exercise the early stop";
  std::cout << "early stops " << stopped << " of 80\n";
}

// With one preference of utility +-1 and w1 = w2 = 1 a class can improve only at its minimal length, so once
// every one-step class is found the search stops (when no class can improve any more) or rules out the lengths
// past the last at which one could (Collector::rule_out_longer); without that rule 2 of these 40 Pf3 and 0 of the Pf4 instances skip any.
// Ruling out one length too many makes the differential tests with preferences fail (checked by mutation).
TEST(DifferentialEarlyStop, LengthsRuledOutWithOnePreferenceMatchOracle) {
  for (int pref : {3, 4}) {  // the oracle is slow on some of these instances with the quantified Pf1, Pf2, Pf5
    int skipped = 0;
    std::size_t total = 0;
    for (int i = 0; i < 40 && !HasFailure(); ++i)
      total += run_instance(7100003ULL + static_cast<std::uint64_t>(i), Config{pref, 1.0}, nullptr, &skipped);
    EXPECT_GT(total, 0u);
    EXPECT_GE(skipped, 8) << "Pf" << pref << ": too few instances skip lengths";
    std::cout << "Pf" << pref << ": stopped early or ruled out lengths in " << skipped << " of 40\n";
  }
}

}  // namespace

namespace {

// The comparison is sensitive: a reasoner run with H-1 disagrees with the oracle at H on some instances
// (guards against a differential test that would pass whatever the reasoner returns).
TEST(DifferentialSanity, DetectsHorizonOffByOne) {
  int differing = 0;
  for (int i = 0; i < 40 && differing == 0; ++i) {
    std::mt19937_64 rng(777 + i);
    oracle::Problem p = random_problem(rng, Config{0, 1.0});
    p.horizon = std::max(p.horizon, 3);
    lgl::reasoning::ReasoningParams params;
    params.horizon = p.horizon - 1;
    params.time_budget = 0.0;
    lgl::reasoning::Reasoner r(params);
    const auto res = r.solve(testutil::to_problem(p));
    const auto expected = oracle::solve(p);
    bool same = res.status == ReasoningStatus::kGoal && res.candidates.size() == expected.size();
    for (const auto& c : res.candidates) {
      const auto it = expected.find(oracle::key_of(c.action, c.next));
      same = same && it != expected.end() && it->second.min_length() == c.length;
    }
    differing += !same;
  }
  EXPECT_GT(differing, 0);
}

}  // namespace
