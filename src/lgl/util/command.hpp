// Runs a shell command and captures its standard output (for calling the lgl-dqn program, and in tests).
#pragma once

#include <string>

namespace lgl {

struct CommandResult {
  std::string out;  ///< everything the command wrote to its standard output
  int status = -1;  ///< exit status; -1 if it was killed by a signal
};

/// Runs `command` through /bin/sh (popen) and waits for it. Throws std::runtime_error if it cannot be started.
CommandResult run_command(const std::string& command);

}  // namespace lgl
