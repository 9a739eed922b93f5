// Strictly decimal numbers from text: the C and yaml-cpp conversions also take "010" as 8, "0x10" as 16 and
// "0x1p-1" as 0.5, and some saturate values that do not fit; inputs here are read as a user writes them.
#pragma once

#include <charconv>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>
#include <type_traits>

namespace lgl {

/// True if `text` is an optional sign ('-' only if `allow_minus`) and at least one digit.
[[nodiscard]] bool is_decimal_integer(std::string_view text, bool allow_minus);

/// True if `text` is a decimal number: an optional sign, digits with at most one '.', at least one digit, and
/// an optional exponent ('e' or 'E', an optional sign, digits). Not hex floats, "inf" or "nan".
[[nodiscard]] bool is_decimal_number(std::string_view text);

/// The finite number `text` denotes (is_decimal_number), or nullopt if it is not one or is out of the range of
/// double (std::stod's out_of_range: "1e400").
[[nodiscard]] std::optional<double> parse_decimal_number(const std::string& text);

/// `x` in the shortest decimal form that reads back to the same double, with ".0" on an integral value as
/// Python's repr ("12.0", "0.25", "1e-05"; "inf", "-inf", "nan"): traces and file names that name a value.
[[nodiscard]] std::string round_trip_text(double x);

/// The integer `text` denotes in decimal ("010" is 10, a leading '+' is allowed), or nullopt if it is not a
/// decimal integer or does not fit T (a '-' for an unsigned T does not).
template <class T>
[[nodiscard]] std::optional<T> parse_decimal_integer(std::string_view text) {
  static_assert(std::is_integral_v<T> && !std::is_same_v<T, bool>);
  if (!is_decimal_integer(text, std::is_signed_v<T>)) return std::nullopt;
  if (text.front() == '+') text.remove_prefix(1);
  T value{};
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || end != text.data() + text.size()) return std::nullopt;
  return value;
}

}  // namespace lgl
