// libFuzzer target: the `lgl reason` JSON input (lgl::parse_json and the input reader), then a short reasoning call (horizon <= 2, 5 ms).
// Only lgl::InputError (bad input) may escape the parser; anything else, or a sanitizer report, is a bug.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include "lgl/reasoning/reason_json.hpp"
#include "lgl/reasoning/reasoner.hpp"
#include "lgl/util/error.hpp"
#include "lgl/util/json.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > 8192) return 0;
  const std::string text(reinterpret_cast<const char*>(data), size);
  lgl::reasoning::ReasonInput in;
  try {
    in = lgl::reasoning::reason_input_from_json(lgl::parse_json(text, "input"));
  } catch (const lgl::InputError&) {
    return 0;
  }
  static lgl::reasoning::Reasoner reasoner;
  in.params.horizon = std::min(in.params.horizon, 2);
  in.params.time_budget = 0.005;
  reasoner.set_params(in.params);
  const auto res = reasoner.solve(in.problem);
  if (res.selected >= static_cast<int>(res.candidates.size())) __builtin_trap();
  for (const auto& c : res.candidates)
    if (c.witness.states.size() != c.witness.actions.size() + 1 || static_cast<int>(c.witness.length()) < c.length)
      __builtin_trap();
  (void)lgl::reasoning::result_to_json(res).dump();
  return 0;
}
