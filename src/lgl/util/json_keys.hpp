// One check for every JSON input: a misspelt key is an error, not a silently kept default.
#pragma once

#include <initializer_list>
#include <string>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "lgl/util/error.hpp"

namespace lgl {

/// Throws InputError "<where>.<key>: unknown key" ("<key>: unknown key" at the root, `where` empty) for the
/// first key of the object `obj` that is not in `known`.
inline void check_json_keys(const nlohmann::json& obj, const std::string& where, std::initializer_list<const char*> known) {
  for (auto it = obj.begin(); it != obj.end(); ++it) {
    bool ok = false;
    for (const char* k : known) ok = ok || it.key() == k;
    if (!ok) throw InputError(fmt::format("{}{}: unknown key", where.empty() ? "" : where + ".", it.key()));
  }
}

}  // namespace lgl
