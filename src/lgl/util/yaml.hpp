// YAML input: loading that rejects a repeated key (yaml-cpp keeps both entries and looks up the first).
#pragma once

#include <charconv>
#include <string>
#include <string_view>
#include <system_error>
#include <type_traits>

#include <yaml-cpp/yaml.h>

namespace lgl {

/// Parses `text`. Throws InputError "<source>:<line>:<column>: bad YAML: <reason>" for a syntax error and
/// "<source>:<line>:<column>: <path>: duplicate key" for a key given twice in one mapping (at any depth), and
/// "<source>:<line>:<column>: [<path>: ]a key must be a name, got null|a sequence|a mapping" for any other key.
YAML::Node parse_yaml(std::string_view text, const std::string& source);

/// True if `text` is a decimal integer: an optional sign ('-' only if `allow_minus`) and digits.
[[nodiscard]] bool is_decimal_integer(std::string_view text, bool allow_minus);

/// True if `text` is a decimal number: an optional sign, digits with at most one '.', at least one digit, and
/// an optional exponent ('e' or 'E', an optional sign, digits). Not hex floats, "inf" or "nan".
[[nodiscard]] bool is_decimal_number(std::string_view text);

/// A scalar of type T; throws InputError "<where>: expected <what>, got '<text>'" otherwise. Integers must be
/// decimal and fit T: yaml-cpp alone reads "010" as 8 and "0x10" as 16.
template <class T>
T yaml_scalar(const YAML::Node& node, const std::string& where, const char* what);

}  // namespace lgl

// ---- implementation
namespace lgl {

[[noreturn]] void throw_yaml_scalar_error(const YAML::Node& node, const std::string& where, const char* what);

template <class T>
T yaml_scalar(const YAML::Node& node, const std::string& where, const char* what) {
  if (!node.IsScalar()) throw_yaml_scalar_error(node, where, what);
  if constexpr (std::is_integral_v<T> && !std::is_same_v<T, bool>) {
    const std::string& text = node.Scalar();
    if (!is_decimal_integer(text, std::is_signed_v<T>)) throw_yaml_scalar_error(node, where, what);
    T value{};
    const char* first = text.data() + (text.front() == '+' ? 1 : 0);
    const auto [end, ec] = std::from_chars(first, text.data() + text.size(), value);
    if (ec != std::errc() || end != text.data() + text.size()) throw_yaml_scalar_error(node, where, what);
    return value;
  } else {
    try {
      return node.as<T>();
    } catch (const YAML::Exception&) {
      throw_yaml_scalar_error(node, where, what);
    }
  }
}

}  // namespace lgl
