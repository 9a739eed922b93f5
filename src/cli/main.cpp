// The `lgl` command-line program. Exit codes: 0 success, 1 internal failure, 2 bad input, 3 an answer was
// written but is incomplete (lgl reason: the time budget ran out), 130 stopped by Ctrl-C or SIGTERM (lgl
// experiment, run, demo: the files are whole).
#include <exception>
#include <iostream>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <yaml-cpp/exceptions.h>

#include "commands.hpp"
#include "interrupt.hpp"
#include "lgl/util/error.hpp"
#include "lgl/util/version.hpp"

int main(int argc, char** argv) {
  CLI::App app{"lgl: the Logical Guidance Layer for highway trajectory planning"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "lgl " + lgl::version_text());
  lgl::cli::add_formula_commands(app);
  lgl::cli::add_sim_commands(app);
  lgl::cli::add_reason_commands(app);
  lgl::cli::add_dqn_commands(app);
  lgl::cli::add_run_commands(app);
  lgl::cli::add_experiment_commands(app);
  lgl::cli::make_numbers_decimal(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // An unknown command word is left over, and CLI11 says only "A subcommand is required": name it, at the
    // top level (`lgl bogus`) and one level down (`lgl experiment bogus`).
    const CLI::App* parent = &app;
    std::string path = "lgl";
    for (int k = 1; k < argc && k <= 2 && argv[k][0] != '-'; ++k) {
      const auto subs = parent->get_subcommands([](const CLI::App*) { return true; });
      if (subs.empty()) break;
      std::string names;
      const CLI::App* match = nullptr;
      for (const CLI::App* sub : subs) {
        names += (names.empty() ? "" : ", ") + sub->get_name();
        if (sub->get_name() == argv[k]) match = sub;
      }
      if (!match) {
        std::cerr << "lgl: error: unknown command '" << path << " " << argv[k] << "' (commands: " << names << "; "
                  << path << " --help)\n";
        return 2;
      }
      parent = match;
      path += std::string(" ") + argv[k];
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
  } catch (const lgl::cli::Interrupted& e) {
    std::cerr << "lgl: " << e.what() << "\n";
    return lgl::cli::kInterruptedStatus;
  } catch (const lgl::cli::IncompleteResult& e) {
    if (!std::cout.flush()) {
      std::cerr << "lgl: error: cannot write to standard output\n";
      return 1;
    }
    std::cerr << "lgl: " << e.what() << "\n";
    return lgl::cli::kIncompleteStatus;
  } catch (const lgl::IoError& e) {  // the machine's failure (a full disk), not an internal one
    std::cerr << "lgl: error: " << e.what() << "\n";
    return 1;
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
