// HTSL text syntax -> AST: formulas, goals and preference files (syntax and choices: docs/htsl.md).
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "lgl/htsl/formula.hpp"
#include "lgl/util/error.hpp"

namespace lgl::htsl {

/// A malformed formula or preference file. what() is "source:line:col: message"; `line` and
/// `column` are 1-based (columns count bytes); `message` is the part after the position.
class ParseError : public lgl::InputError {
 public:
  ParseError(std::string source, int line, int column, std::string message);
  std::string source;
  int line = 0;
  int column = 0;
  std::string message;
};

/// Parses one formula. Sorts of variables are inferred from their uses; an identifier bound by an
/// enclosing quantifier is a variable, any other identifier in a car position is a car constant.
/// Throws ParseError naming the offending token and what was expected.
FormulaPtr parse_formula(std::string_view text, std::string_view source = "<formula>");

/// Parses a preference file: entries `u : formula` (u an integer, may be negative or start with
/// '+'), `#` comments to end of line; an entry's formula ends where the next line starting with
/// `<int> :` begins, or at the end of the text. Preference::source is "source:line".
/// Throws ParseError.
std::vector<Preference> parse_preferences(std::string_view text, std::string_view source);

/// True if the first tokens of `text` (after comments) are `<int> :`, i.e. the text is a preference
/// file rather than a single formula. Never throws.
bool looks_like_preferences(std::string_view text);

}  // namespace lgl::htsl
