// Sub-command registration for the `lgl` program: one function per command family, one file each.
#pragma once

#include <CLI/CLI.hpp>

namespace lgl::cli {

void add_formula_commands(CLI::App& app);  // cmd_formula.cpp: lgl formula check|eval

}  // namespace lgl::cli
