// Ctrl-C (SIGINT) and SIGTERM for the long commands (lgl experiment, run, demo, sim): stop at the next safe point.
#pragma once

#include <stdexcept>

namespace lgl::cli {

/// While alive, the first SIGINT or SIGTERM only sets a flag that the command polls between episodes or
/// simulation steps, so that it stops with its files whole (an experiment finishes and writes the running
/// episodes; a run writes nothing); the handler then restores the default action, so a second signal ends
/// the process at once. The flag is process-wide by necessity (a signal handler can reach nothing else);
/// one scope at a time.
class InterruptScope {
 public:
  InterruptScope();
  ~InterruptScope();
  InterruptScope(const InterruptScope&) = delete;
  InterruptScope& operator=(const InterruptScope&) = delete;
  /// True once a signal arrived while a scope was alive.
  [[nodiscard]] static bool requested();
};

/// Thrown by a command that stopped on a signal; main() prints the message and exits with kInterruptedStatus
/// (128 + SIGINT, as a shell reports a process that Ctrl-C ended).
inline constexpr int kInterruptedStatus = 130;
struct Interrupted : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace lgl::cli
