// Sub-command registration for the `lgl` program: one function per command family, one file each.
#pragma once

#include <CLI/CLI.hpp>

#include "lgl/reasoning/reasoner.hpp"

namespace lgl::cli {

/// reasoning::validate(params) with the fields named as the options that set them (--horizon, --time-budget,
/// --w3); cmd_run.cpp.
void validate_reasoning_options(const reasoning::ReasoningParams& params);

void add_formula_commands(CLI::App& app);  // cmd_formula.cpp: lgl formula check|eval
void add_reason_commands(CLI::App& app);  // cmd_reason.cpp: lgl reason
void add_dqn_commands(CLI::App& app);  // cmd_dqn.cpp: lgl train-dqn (execs lgl-dqn)
void add_run_commands(CLI::App& app);  // cmd_run.cpp: lgl demo | lgl run

void add_experiment_commands(CLI::App& app);  // cmd_experiment.cpp: lgl experiment table1|preferences|summary
void add_sim_commands(CLI::App& app);  // cmd_sim.cpp: lgl sim (highway episodes, traces, NDE calibration)

}  // namespace lgl::cli
