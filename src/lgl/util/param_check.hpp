// Checks of parameter-struct fields: each throws std::invalid_argument naming the field and its value.
#pragma once

#include <cmath>
#include <stdexcept>
#include <string_view>

#include <fmt/format.h>

namespace lgl {

/// `field` + `name` name the value as a user sees it, e.g. "LatticeParams." + "dt" or "rss.rho"; the two are
/// joined only for the message, so a check of a struct's fields in a loop allocates nothing unless one fails
/// (guidance::validate runs for every area, every cycle).
inline void require_finite(double value, std::string_view field, std::string_view name = {}) {
  if (!std::isfinite(value))
    throw std::invalid_argument(fmt::format("{}{}: must be finite, got {}", field, name, value));
}

/// Finite and > 0.
inline void require_positive(double value, std::string_view field, std::string_view name = {}) {
  if (!std::isfinite(value) || !(value > 0.0))
    throw std::invalid_argument(fmt::format("{}{}: must be finite and > 0, got {}", field, name, value));
}

/// In [0, 1].
inline void require_share(double value, std::string_view field) {
  if (!(value >= 0.0 && value <= 1.0))
    throw std::invalid_argument(fmt::format("{}: must be in [0, 1], got {}", field, value));
}

/// Finite and >= 0.
inline void require_non_negative(double value, std::string_view field, std::string_view name = {}) {
  if (!std::isfinite(value) || !(value >= 0.0))
    throw std::invalid_argument(fmt::format("{}{}: must be finite and >= 0, got {}", field, name, value));
}

/// In (0, hi] (so finite).
inline void require_positive_at_most(double value, double hi, std::string_view field) {
  if (!(value > 0.0 && value <= hi))
    throw std::invalid_argument(fmt::format("{}: must be in (0, {}], got {}", field, hi, value));
}

/// In [lo, hi] (so finite).
inline void require_in_range(double value, double lo, double hi, std::string_view field) {
  if (!(value >= lo && value <= hi))
    throw std::invalid_argument(fmt::format("{}: must be in [{}, {}], got {}", field, lo, hi, value));
}

}  // namespace lgl
