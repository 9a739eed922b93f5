// The `lgl` command-line program. Exit codes: 0 success, 1 internal failure, 2 bad input, 3 an answer was
// written but is incomplete (lgl reason: the time budget ran out).
#include <exception>
#include <iostream>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <yaml-cpp/exceptions.h>

#include "commands.hpp"
#include "lgl/util/error.hpp"

int main(int argc, char** argv) {
  CLI::App app{"lgl: the Logical Guidance Layer for highway trajectory planning"};
  app.require_subcommand(1);
  lgl::cli::add_formula_commands(app);
  lgl::cli::add_sim_commands(app);
  lgl::cli::add_reason_commands(app);
  lgl::cli::add_dqn_commands(app);
  lgl::cli::add_run_commands(app);
  lgl::cli::add_experiment_commands(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // An unknown command word is left over, and CLI11 says only "A subcommand is required": name it.
    std::string names;
    bool known = false;
    for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
      names += (names.empty() ? "" : ", ") + sub->get_name();
      known = known || (argc > 1 && sub->get_name() == argv[1]);
    }
    if (argc > 1 && argv[1][0] != '-' && !known) {
      std::cerr << "lgl: error: unknown command '" << argv[1] << "' (commands: " << names << "; lgl --help)\n";
      return 2;
    }
    if (app.exit(e) != 0) return 2;  // --help printed to standard output: checked below like any output
  } catch (const lgl::InputError& e) {
    std::cerr << "lgl: error: " << e.what() << "\n";
    return 2;
  } catch (const nlohmann::json::exception& e) {
    std::cerr << "lgl: error: bad JSON: " << e.what() << "\n";
    return 2;
  } catch (const YAML::Exception& e) {
    std::cerr << "lgl: error: bad YAML: " << e.what() << "\n";
    return 2;
  } catch (const std::invalid_argument& e) {
    std::cerr << "lgl: error: " << e.what() << "\n";
    return 2;
  } catch (const lgl::cli::IncompleteResult& e) {
    if (!std::cout.flush()) {
      std::cerr << "lgl: error: cannot write to standard output\n";
      return 1;
    }
    std::cerr << "lgl: " << e.what() << "\n";
    return lgl::cli::kIncompleteStatus;
  } catch (const std::exception& e) {
    std::cerr << "lgl: internal error: " << e.what() << "\n";
    return 1;
  }
  // A full disk or a closed pipe on standard output must not pass for success (`lgl reason x > out.json`).
  if (!std::cout.flush()) {
    std::cerr << "lgl: error: cannot write to standard output\n";
    return 1;
  }
  return 0;
}
