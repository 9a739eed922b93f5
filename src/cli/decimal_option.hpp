// Decimal-only numeric command-line options, shared by lgl and lgl-dqn: make_numbers_decimal(app).
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "lgl/util/decimal.hpp"

namespace lgl::cli {

/// Integer options are decimal. CLI11 2.1 converts with base detection ("010" is 8, "0x10" is 16) and
/// saturates a value that does not fit (2^64 became 2^64-1), so this transform accepts only an optional sign
/// and digits, writes the value back without leading zeros ("010" is 10) and refuses one beyond 64 bits.
/// (An option's own range check may run first, on CLI11's reading; whatever it lets through is read again
/// here, so the value stored is always the decimal one.) An unsigned option takes no '-', not even "-0", as
/// in the YAML configs (yaml_scalar).
inline CLI::Validator decimal_integer(bool allow_minus) {
  return CLI::Validator(
      [allow_minus](std::string& text) -> std::string {
        if (!is_decimal_integer(text, allow_minus))
          return (allow_minus ? "not a decimal integer: " : "not a non-negative decimal integer: ") + text;
        const std::optional<std::int64_t> value = parse_decimal_integer<std::int64_t>(text);
        if (!value) return (allow_minus ? "out of the range -2^63..2^63-1: " : "out of the range 0..2^63-1: ") + text;
        text = std::to_string(*value);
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

/// Gives every numeric option of `app` and of its subcommands, found by CLI11's type name (INT, UINT, FLOAT),
/// the transform above: one call after all options are added, so that no option is missed.
inline void make_numbers_decimal(CLI::App& app) {
  for (CLI::Option* option : app.get_options()) {
    const std::string full = option->get_type_name();
    const std::string type = full.substr(0, full.find(':'));
    if (type == "INT" || type == "UINT") option->transform(decimal_integer(/*allow_minus=*/type == "INT"));
    else if (type == "FLOAT") option->transform(decimal_number());
  }
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) make_numbers_decimal(*sub);
}

}  // namespace lgl::cli
