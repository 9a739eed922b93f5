// lgl formula check|eval (placeholder until the parser lands).
#include "commands.hpp"

namespace lgl::cli {
void add_formula_commands(CLI::App& app) { app.add_subcommand("formula", "Validate and evaluate HTSL formulas"); }
}  // namespace lgl::cli
