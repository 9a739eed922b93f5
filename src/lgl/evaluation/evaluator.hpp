// Scenario evaluation: ranks reasoning candidates by U = w1*U_effi + w2*U_pref + w3*U_cons (paper eq. 1).
//
// U_effi (= -length) and U_pref come from the candidate's witness (reasoning layer); U_cons is supplied by
// the caller (the guidance layer: measure of the intersection of the candidate's guidance area with the
// previous cycle's). The consistency function may also reject a candidate (std::nullopt: its guidance area
// is empty). Ties in U are broken deterministically: shorter witness first, then more progress
// (reasoning::progress: sum of D(ego, c) in S1, the ego further ahead), then lower candidate index (the
// reasoner's canonical order).
#pragma once

#include <cstddef>
#include <functional>
#include <optional>
#include <vector>

#include "lgl/reasoning/reasoner.hpp"

namespace lgl::evaluation {

struct EvaluationParams {
  double w1 = 1.0;  ///< weight of U_effi
  double w2 = 1.0;  ///< weight of U_pref
  double w3 = 0.0;  ///< weight of U_cons
};

/// U_cons of a candidate, or std::nullopt to discard it (empty guidance area).
using ConsistencyFn = std::function<std::optional<double>(const reasoning::Candidate&, std::size_t index)>;

struct RankedCandidate {
  std::size_t index = 0;  ///< into the candidate vector
  double u_effi = 0.0;
  double u_pref = 0.0;
  double u_cons = 0.0;
  double utility = 0.0;   ///< w1*u_effi + w2*u_pref + w3*u_cons
};

/// All admissible candidates, best first (equal U within rounding: reasoning::goes_before_in_tie, then the lower
/// index). An empty `consistency` gives U_cons = 0 for every candidate; a non-finite U_cons throws
/// std::invalid_argument.
std::vector<RankedCandidate> rank(const std::vector<reasoning::Candidate>& candidates, const EvaluationParams& params,
                                  const ConsistencyFn& consistency = {});

/// Index of the best admissible candidate, or -1.
int select_best(const std::vector<reasoning::Candidate>& candidates, const EvaluationParams& params,
                const ConsistencyFn& consistency = {});

/// The weights of a ReasoningParams.
EvaluationParams evaluation_params(const reasoning::ReasoningParams& params);

}  // namespace lgl::evaluation
