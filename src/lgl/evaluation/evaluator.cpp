#include "lgl/evaluation/evaluator.hpp"

#include <algorithm>

namespace lgl::evaluation {

std::vector<RankedCandidate> rank(const std::vector<reasoning::Candidate>& candidates, const EvaluationParams& params,
                                  const ConsistencyFn& consistency) {
  std::vector<RankedCandidate> out;
  out.reserve(candidates.size());
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    const reasoning::Candidate& c = candidates[i];
    RankedCandidate r;
    r.index = i;
    r.u_effi = c.u_effi;
    r.u_pref = c.u_pref;
    if (consistency) {
      const std::optional<double> u = consistency(c, i);
      if (!u) continue;
      r.u_cons = *u;
    }
    r.utility = params.w1 * r.u_effi + params.w2 * r.u_pref + params.w3 * r.u_cons;
    out.push_back(r);
  }
  // stable: a full tie keeps the lower index first
  std::stable_sort(out.begin(), out.end(), [&](const RankedCandidate& a, const RankedCandidate& b) {
    if (a.utility != b.utility) return a.utility > b.utility;
    return reasoning::goes_before_in_tie(candidates[a.index], candidates[b.index]);
  });
  return out;
}

int select_best(const std::vector<reasoning::Candidate>& candidates, const EvaluationParams& params,
                const ConsistencyFn& consistency) {
  const auto r = rank(candidates, params, consistency);
  return r.empty() ? -1 : static_cast<int>(r.front().index);
}

EvaluationParams evaluation_params(const reasoning::ReasoningParams& p) { return {p.w1, p.w2, p.w3}; }

}  // namespace lgl::evaluation
