// lgl formula check|eval: validate/normalise HTSL goal and preference files, evaluate a formula.
#include <iostream>
#include <memory>
#include <string>

#include <fmt/format.h>

#include "commands.hpp"
#include "lgl/htsl/evaluator.hpp"
#include "lgl/htsl/parser.hpp"
#include "lgl/htsl/printer.hpp"
#include "lgl/htsl/scenario_json.hpp"
#include "lgl/util/error.hpp"
#include "lgl/util/files.hpp"

namespace lgl::cli {

namespace {

// A parse error is reported compiler-style ("file:line:col: message") and exits with code 2.
[[noreturn]] void report(const lgl::htsl::ParseError& e) {
  std::cerr << e.what() << "\n";
  throw CLI::RuntimeError(2);
}

struct CheckOptions {
  std::string file;
};

struct EvalOptions {
  std::string scenario;
  std::size_t step = 0;
  std::string formula;
};

void run_check(const CheckOptions& o) {
  const std::string text = lgl::read_input(o.file);
  const std::string source = lgl::input_name(o.file);
  try {
    if (lgl::htsl::looks_like_preferences(text)) {
      for (const lgl::htsl::Preference& p : lgl::htsl::parse_preferences(text, source))
        std::cout << lgl::htsl::to_string(p) << "\n";
    } else {
      std::cout << lgl::htsl::to_string(*lgl::htsl::parse_formula(text, source)) << "\n";
    }
  } catch (const lgl::htsl::ParseError& e) {
    report(e);
  }
}

void run_eval(const EvalOptions& o) {
  lgl::htsl::FormulaPtr f;
  try {
    f = lgl::htsl::parse_formula(o.formula, "<formula>");
  } catch (const lgl::htsl::ParseError& e) {
    report(e);
  }
  const lgl::htsl::Scenario sc = lgl::htsl::read_scenario_file(o.scenario);
  bool value = false;
  try {
    value = lgl::htsl::holds(*f, sc, o.step);
  } catch (const lgl::InputError& e) {  // a car or step the scenario lacks: name both inputs
    throw lgl::InputError(fmt::format("<formula> on {}: {}", lgl::input_name(o.scenario), e.what()));
  }
  std::cout << (value ? "true" : "false") << "\n";
}

}  // namespace

void add_formula_commands(CLI::App& app) {
  CLI::App* formula = app.add_subcommand("formula", "Validate and evaluate HTSL formulas");
  formula->require_subcommand(1);

  auto check_opts = std::make_shared<CheckOptions>();
  CLI::App* check = formula->add_subcommand(
      "check", "Parse a goal (one formula) or a preference file ('u : formula' entries) and print it normalised");
  check->add_option("file", check_opts->file, "File to check, '-' for stdin")->required();
  check->callback([check_opts] { run_check(*check_opts); });

  auto eval_opts = std::make_shared<EvalOptions>();
  CLI::App* eval = formula->add_subcommand("eval", "Evaluate a formula on a logical scenario (JSON); prints true/false");
  eval->add_option("--scenario", eval_opts->scenario, "Scenario JSON file (format: docs/htsl.md), '-' for stdin")
      ->required();
  eval->add_option("--step", eval_opts->step, "Step at which to evaluate (default 0)")
      ->check(non_negative_int64());
  eval->add_option("formula", eval_opts->formula, "The HTSL formula")->required();
  eval->callback([eval_opts] { run_eval(*eval_opts); });
}

}  // namespace lgl::cli
