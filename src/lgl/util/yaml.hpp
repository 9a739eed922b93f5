// YAML input: loading that rejects a repeated key (yaml-cpp keeps both entries and looks up the first).
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <type_traits>

#include <yaml-cpp/yaml.h>

#include "lgl/util/decimal.hpp"

namespace lgl {

/// Parses `text`. Throws InputError "<source>:<line>:<column>: bad YAML: <reason>" for a syntax error and
/// "<source>:<line>:<column>: <path>: duplicate key" for a key given twice in one mapping (at any depth), and
/// "<source>:<line>:<column>: [<path>: ]a key must be a name, got null|a sequence|a mapping" for any other key.
YAML::Node parse_yaml(std::string_view text, const std::string& source);

/// The node's content as one line of text that ignores comments, layout, quoting style and the order of
/// mapping keys (sorted), e.g. `{a:"1",b:["x","y"]}`: a fingerprint of what a file says, not of how it is
/// written. Aliases are expanded, so call it on a node whose shape was checked (e.g. a loaded config).
std::string canonical_yaml(const YAML::Node& node);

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
    const std::optional<T> value = parse_decimal_integer<T>(node.Scalar());
    if (!value) throw_yaml_scalar_error(node, where, what);
    return *value;
  } else {
    try {
      return node.as<T>();
    } catch (const YAML::Exception&) {
      throw_yaml_scalar_error(node, where, what);
    }
  }
}

}  // namespace lgl
