// Sub-command registration for the `lgl` program: one function per command family, one file each.
#pragma once

#include <cstdint>
#include <limits>
#include <stdexcept>

#include <CLI/CLI.hpp>

#include "decimal_option.hpp"
#include "lgl/reasoning/reasoner.hpp"

namespace lgl::cli {

/// reasoning::validate(params) with the fields named as the options that set them (the weights w1, w2 come
/// only from `lgl reason`'s file, which is checked under its own keys first).
inline void validate_reasoning_options(const reasoning::ReasoningParams& params) {
  reasoning::validate(params, {"--horizon", "--time-budget", "weights.w1", "weights.w2", "--w3"});
}

/// An output path given as '' wrote nothing and exited 0 (an empty --out means "no output" inside).
inline CLI::Validator non_empty_path() {
  return CLI::Validator([](std::string& text) -> std::string { return text.empty() ? "empty path" : ""; }, "PATH");
}

/// Thrown by a command after it wrote a complete answer that must not pass for a full one: `lgl reason` when
/// the time budget ran out (status "timeout", the best found so far). main() prints the message to standard
/// error and exits with kIncompleteStatus, so a script sees it as it would see an error.
inline constexpr int kIncompleteStatus = 3;
struct IncompleteResult : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Seeds and step numbers: 0 .. 2^63-1 (a negative one would wrap when stored unsigned).
inline CLI::Range non_negative_int64() { return CLI::Range(std::int64_t{0}, std::numeric_limits<std::int64_t>::max()); }

void add_formula_commands(CLI::App& app);  // cmd_formula.cpp: lgl formula check|eval
void add_reason_commands(CLI::App& app);  // cmd_reason.cpp: lgl reason
void add_dqn_commands(CLI::App& app);  // cmd_dqn.cpp: lgl train-dqn (execs lgl-dqn)
void add_run_commands(CLI::App& app);  // cmd_run.cpp: lgl demo | lgl run

void add_experiment_commands(CLI::App& app);  // cmd_experiment.cpp: lgl experiment table1|preferences|summary
void add_sim_commands(CLI::App& app);  // cmd_sim.cpp: lgl sim (highway episodes, traces, NDE calibration)

}  // namespace lgl::cli
