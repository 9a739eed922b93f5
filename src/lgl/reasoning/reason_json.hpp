// JSON input and output of `lgl reason` (format documented in docs/reasoning.md).
#pragma once

#include <nlohmann/json.hpp>

#include "lgl/htsl/model.hpp"
#include "lgl/reasoning/reasoner.hpp"

namespace lgl::reasoning {

/// A parsed `lgl reason` input document.
struct ReasonInput {
  ReasoningProblem problem;
  ReasoningParams params;  ///< horizon, weights and time_budget from the document, defaults otherwise
  htsl::RssParams rss;     ///< used to classify `cars`
};

/// Reads an input document: `lanes` (number), either `cars` ([{id, lane, s, v, length}], selected with
/// htsl::select_cars) or `snapshot` ({lanes: {car: lane}, dist: [[c1, c2, D], ...]} with every unordered
/// pair once), optional `goal` (string), `preferences` ([ "u : formula" ]), `horizon`, `time_budget` [s],
/// `weights` {w1, w2, w3}, `rss` {rho, a_accel, a_brake_min, a_brake_max}, `selection`
/// {front_range, rear_range} [m], `prediction` {car: [action, ...]}. Unknown keys are rejected.
/// Throws lgl::InputError naming the field, e.g. "cars[2].v: expected a number".
ReasonInput reason_input_from_json(const nlohmann::json& doc);

/// The result as JSON: status, candidates (action, next {lane, dist: {car: D(car, ego)}}, length, u_effi,
/// u_pref, utility, witness [{action, lane, dist}]), selected (index or null), stats.
nlohmann::json result_to_json(const ReasoningResult& result);

}  // namespace lgl::reasoning
