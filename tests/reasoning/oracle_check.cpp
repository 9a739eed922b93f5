#include "oracle_check.hpp"

#include <gtest/gtest.h>

#include <map>
#include <set>

#include "lgl/htsl/evaluator.hpp"

namespace testutil {

int utility_of_mask(const std::vector<lgl::htsl::Preference>& prefs, unsigned mask) {
  int u = 0;
  for (std::size_t k = 0; k < prefs.size(); ++k)
    if (mask & (1u << k)) u += prefs[k].utility;
  return u;
}

void expect_matches_oracle(const oracle::Problem& p, const lgl::reasoning::ReasoningResult& res, double w1, double w2,
                           bool witness_order) {
  using lgl::reasoning::ReasoningStatus;
  auto expected = oracle::solve(p);
  const bool goal = !expected.empty();
  if (goal) {
    EXPECT_EQ(res.status, ReasoningStatus::kGoal);
  } else {
    expected = oracle::one_step(p);
    EXPECT_EQ(res.status, expected.empty() ? ReasoningStatus::kUnsat : ReasoningStatus::kFallback);
  }
  ASSERT_EQ(res.candidates.size(), expected.size());
  std::vector<int> u;
  for (const auto& pf : p.prefs) u.push_back(pf.utility);
  std::map<std::vector<int>, oracle::WitnessQuery> queries;  // the first witnesses, found in one search
  for (const lgl::reasoning::Candidate& c : res.candidates) {
    const auto it = expected.find(oracle::key_of(c.action, c.next));
    if (it == expected.end()) {
      ADD_FAILURE() << "candidate not in the oracle's set: " << lgl::htsl::to_string(c.action);
      continue;
    }
    // The best (length, preference utility), and "equally good" as the reasoner decides it: utility_difference
    // 0 (ties within rounding, docs/reasoning.md "Equally good"), not an exact == of the rounded sums.
    int best_n = 0, best_u = 0;
    bool any = false;
    for (const auto& [n, m] : it->second.achievable) {
      const int um = utility_of_mask(p.prefs, m);
      if (!any || lgl::reasoning::utility_difference(n, um, best_n, best_u, w1, w2) > 0) {
        best_n = n;
        best_u = um;
        any = true;
      }
    }
    auto equally_good = [&](int n, unsigned m) {
      return lgl::reasoning::utility_difference(n, utility_of_mask(p.prefs, m), best_n, best_u, w1, w2) == 0.0;
    };
    SCOPED_TRACE(::testing::Message() << "candidate " << lgl::htsl::to_string(c.action) << " ego lane at S1 "
                                      << c.next.lane[0] << " length " << c.length);
    EXPECT_EQ(c.length, it->second.min_length());
    EXPECT_EQ(lgl::reasoning::utility_difference(static_cast<int>(c.witness.length()), c.u_pref, best_n, best_u, w1, w2), 0.0)
        << "utility " << c.utility << " is not the best, " << w1 * -best_n + w2 * best_u;
    int shortest_best = -1;  // the witness must be a shortest among the scenarios attaining the best
    for (const auto& [n, m] : it->second.achievable)
      if (equally_good(n, m)) {
        shortest_best = n;
        break;
      }
    const lgl::htsl::Scenario& w = c.witness;
    EXPECT_EQ(static_cast<int>(w.length()), shortest_best);
    if (goal && witness_order) {  // and among those the first in the documented order (checked below)
      oracle::WitnessQuery& q = queries[it->first];
      q.length = shortest_best;
      for (const auto& [n, m] : it->second.achievable)
        if (n == shortest_best && equally_good(n, m)) q.masks.insert(m);
    }
    EXPECT_EQ(w.cars, p.s0.cars);
    EXPECT_EQ(oracle::check_scenario(p, w, goal), "");  // legal transitions, safety, goal only at the end
    ASSERT_GE(w.states.size(), 2u);
    EXPECT_EQ(w.states.at(1), c.next);
    EXPECT_EQ(w.actions.at(0).at(0), c.action);
    EXPECT_EQ(c.u_pref, utility_of_mask(p.prefs, oracle::preference_mask(p, w)));
    EXPECT_EQ(c.u_pref, lgl::htsl::preference_utility(p.prefs, w));  // the htsl evaluator agrees
    EXPECT_DOUBLE_EQ(c.u_effi, -static_cast<double>(w.length()));
    EXPECT_DOUBLE_EQ(c.utility, w1 * c.u_effi + w2 * c.u_pref);
    if (goal) {
      const std::size_t n = w.length();
      EXPECT_TRUE(lgl::htsl::holds(*p.goal_phi, w, n));
      for (std::size_t i = 1; i < n; ++i) EXPECT_FALSE(lgl::htsl::holds(*p.goal_phi, w, i));
    }
  }
  if (queries.empty()) return;
  const std::map<std::vector<int>, lgl::htsl::Scenario> first = oracle::first_witnesses(p, queries);
  for (const lgl::reasoning::Candidate& c : res.candidates) {
    const std::vector<int> key = oracle::key_of(c.action, c.next);
    if (!queries.count(key)) continue;  // not in the oracle's set: reported above
    const auto f = first.find(key);
    const bool same = f != first.end() && c.witness.states == f->second.states && c.witness.actions == f->second.actions;
    EXPECT_TRUE(same) << "candidate " << lgl::htsl::to_string(c.action) << " ego lane at S1 " << c.next.lane[0]
                      << ": not the first witness in the fixed order"
                      << (f == first.end() ? " (the oracle found no scenario of that length and masks)" : "");
  }
}

}  // namespace testutil
