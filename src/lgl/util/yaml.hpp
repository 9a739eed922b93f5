// YAML input: loading that rejects a repeated key (yaml-cpp keeps both entries and looks up the first).
#pragma once

#include <string>
#include <string_view>

#include <yaml-cpp/yaml.h>

namespace lgl {

/// Parses `text`. Throws InputError "<source>:<line>:<column>: bad YAML: <reason>" for a syntax error and
/// "<source>:<line>:<column>: <path>: duplicate key" for a key given twice in one mapping (at any depth), and
/// "<source>:<line>:<column>: [<path>: ]a key must be a name, got null|a sequence|a mapping" for any other key.
YAML::Node parse_yaml(std::string_view text, const std::string& source);

}  // namespace lgl
