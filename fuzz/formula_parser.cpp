// libFuzzer target: HTSL formula and preference parsing, plus the print -> parse round trip.
// Only ParseError / InputError may escape the parser; any other exception, a crash or a
// round-trip mismatch aborts. How to run: docs/fuzzing.md, "formula parser".
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

#include "lgl/htsl/parser.hpp"
#include "lgl/htsl/printer.hpp"
#include "lgl/util/error.hpp"

namespace {

void check_round_trip(const lgl::htsl::Formula& f) {
  const std::string text = lgl::htsl::to_string(f);
  lgl::htsl::FormulaPtr back;
  try {
    back = lgl::htsl::parse_formula(text, "<printed>");
  } catch (const lgl::InputError& e) {
    std::fprintf(stderr, "printed form does not parse:\n%s\n%s\n", text.c_str(), e.what());
    std::abort();
  }
  if (!lgl::htsl::equal(f, *back) || lgl::htsl::to_string(*back) != text) {
    std::fprintf(stderr, "round trip mismatch:\n%s\n%s\n", text.c_str(), lgl::htsl::to_string(*back).c_str());
    std::abort();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    check_round_trip(*lgl::htsl::parse_formula(text, "<fuzz>"));
  } catch (const lgl::InputError&) {
  }
  try {
    for (const lgl::htsl::Preference& p : lgl::htsl::parse_preferences(text, "<fuzz>")) {
      check_round_trip(*p.formula);
      const auto again = lgl::htsl::parse_preferences(lgl::htsl::to_string(p), "<printed>");
      if (again.size() != 1 || again[0].utility != p.utility) {
        std::fprintf(stderr, "preference round trip mismatch: %s\n", lgl::htsl::to_string(p).c_str());
        std::abort();
      }
    }
  } catch (const lgl::InputError&) {
  }
  (void)lgl::htsl::looks_like_preferences(text);
  return 0;
}
