// Decimal-only integer command-line options, shared by lgl and lgl-dqn.
#pragma once

#include <charconv>
#include <cstdint>
#include <string>
#include <system_error>

#include <CLI/CLI.hpp>

#include "lgl/util/yaml.hpp"

namespace lgl::cli {

/// Integer options are decimal. CLI11 2.1 converts with base detection ("010" is 8, "0x10" is 16) and
/// saturates a value that does not fit (2^64 became 2^64-1), so this transform, added before an option's
/// own checks, accepts only an optional sign and digits, writes the value back without leading zeros
/// ("010" is 10) and refuses one beyond 64 bits.
inline CLI::Validator decimal_integer() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        if (!is_decimal_integer(text, /*allow_minus=*/true)) return "not a decimal integer: " + text;
        std::int64_t value = 0;
        const char* first = text.data() + (text.front() == '+' ? 1 : 0);
        const auto [end, ec] = std::from_chars(first, text.data() + text.size(), value);
        if (ec != std::errc() || end != text.data() + text.size()) return "out of the 64-bit range: " + text;
        text = std::to_string(value);
        return {};
      },
      "DECIMAL");
}

/// Floating-point options are decimal too: CLI11 converts with strtod, so "0x10" was 16 s and "0x1p-1" a
/// density of 0.5. "inf" and "nan" are refused here as well (no option takes them).
inline CLI::Validator decimal_number() {
  return CLI::Validator(
      [](std::string& text) -> std::string { return is_decimal_number(text) ? "" : "not a decimal number: " + text; },
      "DECIMAL");
}

}  // namespace lgl::cli
