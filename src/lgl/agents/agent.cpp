#include "lgl/agents/agent.hpp"

#include <algorithm>
#include <cmath>

namespace lgl::agents {

const char* to_string(FallbackReason reason) {
  switch (reason) {
    case FallbackReason::kUnsat: return "unsat";
    case FallbackReason::kTimeout: return "timeout";
    case FallbackReason::kReasonerError: return "reasoner_error";
    case FallbackReason::kEmptyArea: return "empty_area";
    case FallbackReason::kNoTrajectory: return "no_trajectory";
  }
  return "?";
}

double percentile(std::vector<double> samples, double p) {
  if (samples.empty()) return 0.0;
  std::sort(samples.begin(), samples.end());
  const double pos = std::clamp(p, 0.0, 1.0) * static_cast<double>(samples.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, samples.size() - 1);
  return samples[lo] + (pos - static_cast<double>(lo)) * (samples[hi] - samples[lo]);
}

}  // namespace lgl::agents
