// Files for tests: an empty folder of their own under the test temp folder, a file's whole content, and a
// child process that file modes bind also when the tests run as root.
#pragma once

#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <string>

#include <gtest/gtest.h>

namespace lgl::test {

/// An empty folder `<TempDir>/<prefix><name>`, made afresh (what a test left there before is removed).
inline std::filesystem::path fresh_dir(const std::string& prefix, const std::string& name) {
  const std::filesystem::path d = std::filesystem::path(::testing::TempDir()) / (prefix + name);
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

/// Everything in the file at `p`, byte for byte; "" if it cannot be read.
inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

/// Puts `dir` first on PATH while alive, so that a stand-in program there is found before the real one, and
/// restores PATH however the test leaves the scope (an unexpected exception too).
class PathPrefix {
 public:
  explicit PathPrefix(const std::filesystem::path& dir) {
    const char* old = std::getenv("PATH");
    had_ = old != nullptr;
    saved_ = old ? old : "";
    ::setenv("PATH", (dir.string() + ":" + saved_).c_str(), 1);
  }
  ~PathPrefix() {
    if (had_) {
      ::setenv("PATH", saved_.c_str(), 1);
    } else {
      ::unsetenv("PATH");
    }
  }
  PathPrefix(const PathPrefix&) = delete;
  PathPrefix& operator=(const PathPrefix&) = delete;

 private:
  bool had_ = false;
  std::string saved_;
};

/// Runs `body` in a forked child that, when the tests run as root (as CI does; root passes every permission
/// check), has become nobody (uid and gid 65534) first. `body` returns "" or what failed; so does this
/// (also "the child did not finish" or "cannot become nobody"). Folders the child must write to have to be
/// nobody's (chown) or open to all.
inline std::string in_unprivileged_child(const std::function<std::string()>& body) {
  int pipe_fds[2];
  if (::pipe(pipe_fds) != 0) return "cannot make a pipe";
  const pid_t child = ::fork();
  if (child < 0) return "cannot fork";
  if (child == 0) {
    ::close(pipe_fds[0]);
    std::string report;
    if (::geteuid() == 0 && (::setgid(65534) != 0 || ::setuid(65534) != 0)) {
      report = "cannot become nobody";
    } else {
      try {
        report = body();
      } catch (const std::exception& e) {
        report = std::string("exception: ") + e.what();
      }
    }
    const ssize_t written = ::write(pipe_fds[1], report.data(), report.size());
    ::_exit(written == static_cast<ssize_t>(report.size()) ? 0 : 1);
  }
  ::close(pipe_fds[1]);
  std::string report;
  char buf[512];
  for (ssize_t n; (n = ::read(pipe_fds[0], buf, sizeof buf)) > 0;) report.append(buf, static_cast<std::size_t>(n));
  ::close(pipe_fds[0]);
  int status = 0;
  if (::waitpid(child, &status, 0) != child || !WIFEXITED(status) || WEXITSTATUS(status) != 0)
    return "the child did not finish: " + report;
  return report;
}

}  // namespace lgl::test
