// HTSL AST -> text with minimal parentheses; a parsed formula's text parses back to an equal AST.
#pragma once

#include <string>

#include "lgl/htsl/formula.hpp"

namespace lgl::htsl {

/// The formula in the text syntax of docs/htsl.md, with only the parentheses that precedence,
/// associativity and quantifier scope need. For every f that parse_formula returns, parse_formula(to_string(f))
/// is equal(.., f) (an AST the parser cannot produce, such as `1 = 1`, may print as text it refuses).
std::string to_string(const Formula& f);

/// "u : formula".
std::string to_string(const Preference& p);

/// One term: a variable's name, a car id, a lane number, leftmost/rightmost, -2..2 or an action.
std::string to_string(const Term& t);

}  // namespace lgl::htsl
