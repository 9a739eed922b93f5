#include "interrupt.hpp"

#include <signal.h>

#include <csignal>

namespace lgl::cli {
namespace {

volatile std::sig_atomic_t g_requested = 0;
struct sigaction g_old_int {}, g_old_term {};

extern "C" void on_signal(int signo) {
  g_requested = 1;
  struct sigaction dfl {};
  dfl.sa_handler = SIG_DFL;
  sigemptyset(&dfl.sa_mask);
  ::sigaction(signo, &dfl, nullptr);  // a second signal: the default action (the process ends)
}

}  // namespace

InterruptScope::InterruptScope() {
  g_requested = 0;
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;  // reads and writes in progress go on; the flag is polled
  ::sigaction(SIGINT, &sa, &g_old_int);
  ::sigaction(SIGTERM, &sa, &g_old_term);
}

InterruptScope::~InterruptScope() {
  ::sigaction(SIGINT, &g_old_int, nullptr);
  ::sigaction(SIGTERM, &g_old_term, nullptr);
}

bool InterruptScope::requested() { return g_requested != 0; }

}  // namespace lgl::cli
