// JSON input: parsing that rejects a repeated key, and the check that rejects an unknown one.
#pragma once

#include <initializer_list>
#include <string>
#include <string_view>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "lgl/util/error.hpp"

namespace lgl {

/// Parses `text`. Throws InputError "<source>: bad JSON: <reason>" for a syntax error (or a number too
/// large for a double), and "<source>: <path>: duplicate key" for a key given twice in one object (e.g.
/// "scene.json: cars[2].v: duplicate key"): nlohmann would keep the last one silently.
nlohmann::json parse_json(std::string_view text, const std::string& source);

/// Throws InputError "<where>.<key>: unknown key" ("<key>: unknown key" at the root, `where` empty) for the
/// first key of the object `obj` that is not in `known`.
inline void check_json_keys(const nlohmann::json& obj, const std::string& where, std::initializer_list<const char*> known) {
  for (auto it = obj.begin(); it != obj.end(); ++it) {
    bool ok = false;
    for (const char* k : known) ok = ok || it.key() == k;
    if (!ok) throw InputError(key_path(where, it.key()) + ": unknown key");
  }
}

}  // namespace lgl
