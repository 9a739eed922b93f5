#include "lgl/util/decimal.hpp"

#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

namespace lgl {

std::string round_trip_text(double x) {
  std::string s = fmt::format("{}", x);  // fmt's default: the shortest round-trip form
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

bool is_decimal_integer(std::string_view text, bool allow_minus) {
  std::size_t i = 0;
  if (i < text.size() && (text[i] == '+' || (allow_minus && text[i] == '-'))) ++i;
  if (i == text.size()) return false;
  for (; i < text.size(); ++i)
    if (text[i] < '0' || text[i] > '9') return false;
  return true;
}

bool is_decimal_number(std::string_view text) {
  std::size_t i = 0, digits = 0;
  if (i < text.size() && (text[i] == '+' || text[i] == '-')) ++i;
  bool dot = false;
  for (; i < text.size(); ++i) {
    if (text[i] >= '0' && text[i] <= '9') ++digits;
    else if (text[i] == '.' && !dot) dot = true;
    else break;
  }
  if (digits == 0) return false;
  if (i == text.size()) return true;
  if (text[i] != 'e' && text[i] != 'E') return false;
  return is_decimal_integer(text.substr(i + 1), /*allow_minus=*/true);  // the exponent
}

std::optional<double> parse_decimal_number(const std::string& text) {
  if (!is_decimal_number(text)) return std::nullopt;
  try {
    const double value = std::stod(text);  // the whole text: a decimal number leaves nothing over
    if (std::isfinite(value)) return value;
  } catch (const std::out_of_range&) {
  }
  return std::nullopt;
}

}  // namespace lgl
