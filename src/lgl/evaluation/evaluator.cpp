#include "lgl/evaluation/evaluator.hpp"

#include <cmath>
#include <cstddef>
#include <stdexcept>

#include <fmt/format.h>

namespace lgl::evaluation {

std::vector<RankedCandidate> rank(const std::vector<reasoning::Candidate>& candidates, const EvaluationParams& params,
                                  const ConsistencyFn& consistency) {
  std::vector<RankedCandidate> admissible;
  admissible.reserve(candidates.size());
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    const reasoning::Candidate& c = candidates[i];
    RankedCandidate r;
    r.index = i;
    r.u_effi = c.u_effi;
    r.u_pref = c.u_pref;
    if (consistency) {
      const std::optional<double> u = consistency(c, i);
      if (!u) continue;
      if (!std::isfinite(*u))  // it would break the ranking's order (a NaN went first)
        throw std::invalid_argument(fmt::format("evaluation: U_cons of candidate {} is {}, not a finite number", i, *u));
      r.u_cons = *u;
    }
    r.utility = params.w1 * r.u_effi + params.w2 * r.u_pref + params.w3 * r.u_cons;
    admissible.push_back(r);
  }
  // Best first by repeated selection, as the reasoner picks `selected` (reasoning::ranks_before): its
  // comparison ties within rounding, which need not be transitive, and a sort needs it to be (the candidates are
  // tens, not thousands). `admissible` stays in index order, so a full tie keeps the lower index first.
  const auto goes_before = [&](const RankedCandidate& a, const RankedCandidate& b) {
    return reasoning::ranks_before(candidates[a.index], candidates[b.index], params.w1, params.w2,
                                   params.w3 * (a.u_cons - b.u_cons));
  };
  std::vector<RankedCandidate> out;
  out.reserve(admissible.size());
  while (!admissible.empty()) {
    std::size_t best = 0;
    for (std::size_t k = 1; k < admissible.size(); ++k)
      if (goes_before(admissible[k], admissible[best])) best = k;
    out.push_back(admissible[best]);
    admissible.erase(admissible.begin() + static_cast<std::ptrdiff_t>(best));
  }
  return out;
}

int select_best(const std::vector<reasoning::Candidate>& candidates, const EvaluationParams& params,
                const ConsistencyFn& consistency) {
  const auto r = rank(candidates, params, consistency);
  return r.empty() ? -1 : static_cast<int>(r.front().index);
}

EvaluationParams evaluation_params(const reasoning::ReasoningParams& p) { return {p.w1, p.w2, p.w3}; }

}  // namespace lgl::evaluation
