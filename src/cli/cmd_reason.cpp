// lgl reason: scenario reasoning + evaluation on one JSON input (format: docs/reasoning.md).
#include <iostream>
#include <optional>
#include <string>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "lgl/evaluation/evaluator.hpp"
#include "lgl/reasoning/reason_json.hpp"
#include "lgl/reasoning/reasoner.hpp"
#include "lgl/util/error.hpp"
#include "lgl/util/files.hpp"
#include "lgl/util/json.hpp"

namespace lgl::cli {
namespace {

struct ReasonOptions {
  std::string file = "-";
  bool print_program = false;
  std::optional<int> horizon;
  std::optional<double> time_budget;
};

void run_reason(const ReasonOptions& opt) {
  const std::string source = input_name(opt.file);
  const nlohmann::json doc = parse_json(read_input(opt.file), source);
  reasoning::ReasonInput in;
  try {
    in = reasoning::reason_input_from_json(doc);
    reasoning::validate(in.params);  // the file's values, named with the file
  } catch (const InputError& e) {
    throw InputError(fmt::format("{}: {}", source, e.what()));
  }
  if (opt.horizon) in.params.horizon = *opt.horizon;
  if (opt.time_budget) in.params.time_budget = *opt.time_budget;
  validate_reasoning_options(in.params);  // the flags' values, named as the flags
  reasoning::Reasoner reasoner(in.params);
  if (opt.print_program) {
    std::cout << reasoner.program_text(in.problem);
    return;
  }
  reasoning::ReasoningResult res = reasoner.solve(in.problem);
  res.selected = evaluation::select_best(res.candidates, evaluation::evaluation_params(in.params));
  std::cout << reasoning::result_to_json(res).dump(2) << "\n";
  if (res.status == reasoning::ReasoningStatus::kTimeout) {
    const std::size_t n = res.candidates.size();
    const std::string what =
        res.goal_free ? fmt::format(" with \"goal_free\": no scenario reaches the goal within H, and the {} goal-free "
                                    "one-step successor(s) found so far may not be all", n)
                      : fmt::format(", the {} candidate(s) found so far (lengths and utilities not proven best)", n);
    throw IncompleteResult(fmt::format(
        "{}: the time budget of {} s ran out: status \"timeout\"{}; a larger --time-budget or 0 (none) gives the full {}",
        source, in.params.time_budget, what, res.goal_free ? "fallback answer" : "answer"));
  }
}

}  // namespace

void add_reason_commands(CLI::App& app) {
  auto opt = std::make_shared<ReasonOptions>();
  CLI::App* sub = app.add_subcommand("reason", "Scenario reasoning: distinct goal-reaching next snapshots (JSON in, JSON out)");
  sub->add_option("file", opt->file, "input JSON file, '-' for stdin")->capture_default_str();
  sub->add_flag("--print-program", opt->print_program, "print the ASP program instead of solving");
  sub->add_option("--horizon", opt->horizon, "longest scenario H [steps] (default 12 or the input's horizon)");
  sub->add_option("--time-budget", opt->time_budget, "time budget of the call [s] (default 0.020; <= 0: none)");
  sub->callback([opt] { run_reason(*opt); });
}

}  // namespace lgl::cli
