// Logical scenarios <-> JSON (format documented in docs/htsl.md, "JSON scenario format").
#pragma once

#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "lgl/htsl/model.hpp"

namespace lgl::htsl {

/// Reads {"lanes": M, "cars": ["ego", ...], "states": [{"lanes": {...}, "dist": [[c1, c2, d], ...]}, ...],
///        "actions": [{"ego": "cut_left"}, ...]}.
/// One dist entry per unordered pair (the other orientation follows by antisymmetry; a pair given
/// twice must agree); a car missing from an action step does `keep`; "actions" may be omitted for a
/// single state. Throws lgl::InputError naming the JSON path, e.g. "states[1].dist[3]: unknown car 'c9'".
Scenario scenario_from_json(const nlohmann::json& j);

/// The inverse of scenario_from_json: dist entries for every pair i < j in car order, actions other
/// than keep only. scenario_from_json(scenario_to_json(sc)) == sc for a valid sc.
nlohmann::json scenario_to_json(const Scenario& sc);

/// Reads a scenario from a JSON file ("-" = stdin); errors are prefixed with the path.
Scenario read_scenario_file(const std::string& path);

}  // namespace lgl::htsl
