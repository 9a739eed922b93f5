// Wall-clock intervals in milliseconds, for latency counters.
#pragma once

#include <chrono>

namespace lgl {

/// Wall time since `start` [ms] (steady clock).
inline double ms_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace lgl
