#include "lgl/viz/video.hpp"

#include <fcntl.h>
#include <pthread.h>
#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <ctime>
#include <optional>
#include <stdexcept>
#include <string>
#include <sys/wait.h>

#include "lgl/util/error.hpp"

namespace lgl::viz {
namespace {

// Single-quotes a string for /bin/sh.
std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) {
    if (c == '\'') q += "'\\''";
    else q += c;
  }
  return q + "'";
}

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// Runs fn() with SIGPIPE blocked for this thread, so that writing to (or flushing into) a dead ffmpeg gives EPIPE
// instead of killing the process; a SIGPIPE raised meanwhile is consumed before the mask is restored.
template <class Fn>
auto with_sigpipe_blocked(Fn&& fn) {
  sigset_t block, old;
  sigemptyset(&block);
  sigaddset(&block, SIGPIPE);
  pthread_sigmask(SIG_BLOCK, &block, &old);
  struct Restore {
    sigset_t& block;
    sigset_t& old;
    ~Restore() {
      const timespec zero{0, 0};
      while (sigtimedwait(&block, nullptr, &zero) > 0) {
      }
      pthread_sigmask(SIG_SETMASK, &old, nullptr);
    }
  } restore{block, old};
  return fn();
}

bool write_all(std::FILE* pipe, const void* data, std::size_t n) {
  return with_sigpipe_blocked([&] { return std::fwrite(data, 1, n, pipe) == n && std::fflush(pipe) == 0; });
}

// The exit status of child `pid` (waitpid's), -1 if it cannot be waited for.
int wait_for(int pid) {
  int status = 0;
  while (waitpid(pid, &status, 0) == -1)
    if (errno != EINTR) return -1;
  return status;
}

// SIGKILLs the encoder's process group (it leads one, start_shell), so that no child of it is left either; the
// pid alone if there is no such group (setpgid failed).
void kill_encoder(int pid) {
  if (kill(-pid, SIGKILL) != 0) kill(pid, SIGKILL);
}

// As wait_for, polling `cancelled` meanwhile; empty once it returned true. Either way (or if it throws) the
// child is reaped: killed first unless it ended.
std::optional<int> wait_unless(int pid, const std::function<bool()>& cancelled) {
  constexpr timespec kPoll{0, 5'000'000};  // 5 ms: far below a GIF's encoding, a negligible share of a core
  const auto kill_and_reap = [pid] {
    kill_encoder(pid);
    wait_for(pid);
  };
  for (;;) {
    int status = 0;
    const pid_t r = waitpid(pid, &status, WNOHANG);
    if (r == pid) return status;
    if (r == -1 && errno != EINTR) return -1;
    bool stop = false;
    try {
      stop = cancelled();
    } catch (...) {
      kill_and_reap();
      throw;
    }
    if (stop) {
      kill_and_reap();
      return std::nullopt;
    }
    nanosleep(&kPoll, nullptr);
  }
}

// Starts `/bin/sh -c command` with a pipe to its standard input, in a process group of its own, so that a
// terminal's Ctrl-C reaches lgl only: lgl stops at its next safe point and removes the partial file, where
// ffmpeg, interrupted too, printed its own "Error writing trailer" beside lgl's message (review 23). If lgl dies
// first, the child sees the end of its input and ends (no PR_SET_PDEATHSIG: it follows the thread that forked,
// so a writer made on a worker thread lost ffmpeg when that thread ended, review 33). Returns the pipe; `pid`
// receives the child's.
std::FILE* start_shell(const std::string& command, int& pid) {
  int fds[2];
  if (pipe2(fds, O_CLOEXEC) != 0) return nullptr;
  const pid_t child = fork();
  if (child == 0) {  // only async-signal-safe calls until exec (lgl has threads)
    setpgid(0, 0);
    if (dup2(fds[0], STDIN_FILENO) == -1) _exit(127);
    execl("/bin/sh", "sh", "-c", command.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  ::close(fds[0]);
  if (child == -1) {
    ::close(fds[1]);
    return nullptr;
  }
  setpgid(child, child);  // as the child does: whichever runs first
  std::FILE* pipe = fdopen(fds[1], "w");
  if (!pipe) {
    ::close(fds[1]);
    kill(child, SIGKILL);
    wait_for(child);
    return nullptr;
  }
  pid = child;
  return pipe;
}

}  // namespace

bool ffmpeg_available() {
  return std::system("command -v ffmpeg >/dev/null 2>&1") == 0;
}

VideoFormat video_format_for(const std::string& path) {
  if (ends_with(path, ".gif")) return VideoFormat::kGif;
  if (ends_with(path, ".mp4")) return VideoFormat::kMp4;
  throw std::invalid_argument("viz: " + path + ": unknown video extension (expected .gif or .mp4)");
}

VideoWriter::VideoWriter(std::string path, int width, int height, double fps, VideoFormat format)
    : path_(std::move(path)), width_(width), height_(height) {
  if (width <= 0 || height <= 0) throw std::invalid_argument("viz::VideoWriter: " + path_ + ": bad frame size");
  if (!(fps > 0.0) || !std::isfinite(fps)) throw std::invalid_argument("viz::VideoWriter: " + path_ + ": fps must be > 0");
  if (!ffmpeg_available())
    throw std::runtime_error("ffmpeg not found on PATH: it is needed to write " + path_ +
                             " (install the ffmpeg package)");
  file_ = std::make_unique<AtomicFile>(path_, ".part");
  std::string cmd = "ffmpeg -nostdin -y -loglevel error -f rawvideo -pix_fmt rgb24 -s " +
                    std::to_string(width) + "x" + std::to_string(height) + " -r " + std::to_string(fps) +
                    " -i - ";
  if (format == VideoFormat::kGif) {
    cmd += "-vf \"split[a][b];[a]palettegen[p];[b][p]paletteuse\" -loop 0 -f gif ";
  } else {
    cmd += "-vf \"pad=ceil(iw/2)*2:ceil(ih/2)*2\" -c:v libx264 -pix_fmt yuv420p -movflags +faststart -f mp4 ";
  }
  cmd += shell_quote(file_->write_path());
  // exec, so that killing the shell's pid kills ffmpeg itself
  pipe_ = start_shell("exec " + cmd, pid_);
  if (!pipe_) throw std::runtime_error("viz::VideoWriter: " + path_ + ": cannot start ffmpeg");
}

VideoWriter::~VideoWriter() {
  // Not close(): a writer destroyed without it (e.g. an episode that threw, or an interrupted run) leaves no
  // partial file, and ffmpeg is stopped, not left to encode the frames it has.
  if (pipe_) end_encoder(/*kill_it=*/true);
  file_.reset();
}

void VideoWriter::close_input(bool kill_it) {
  if (kill_it) kill_encoder(pid_);
  with_sigpipe_blocked([this] { return std::fclose(pipe_); });  // ffmpeg sees the end of its input
  pipe_ = nullptr;
}

int VideoWriter::end_encoder(bool kill_it) {
  close_input(kill_it);
  return wait_for(pid_);
}

void VideoWriter::add(const Image& frame) {
  if (!pipe_) throw std::runtime_error("viz::VideoWriter: " + path_ + ": writer is closed");
  if (frame.width != width_ || frame.height != height_ ||
      frame.rgb.size() != static_cast<std::size_t>(width_) * height_ * 3)
    throw std::invalid_argument("viz::VideoWriter: " + path_ + ": frame " + std::to_string(frames_) +
                                " has size " + std::to_string(frame.width) + "x" +
                                std::to_string(frame.height) + ", expected " + std::to_string(width_) +
                                "x" + std::to_string(height_));
  if (!write_all(pipe_, frame.rgb.data(), frame.rgb.size())) {
    end_encoder(/*kill_it=*/false);
    file_.reset();  // removes the partial file
    // ffmpeg died writing the file (a full disk) or of a signal: the machine's failure, not an internal one
    throw IoError(path_ + ": cannot write: ffmpeg stopped accepting frames");
  }
  ++frames_;
}

void VideoWriter::close() {
  finish();
  commit();
}

void VideoWriter::commit() {
  if (file_) file_->commit();
}

void VideoWriter::finish(const std::function<bool()>& cancelled) {
  if (!pipe_) return;
  close_input(/*kill_it=*/false);  // ffmpeg completes the file
  const std::optional<int> waited = cancelled ? wait_unless(pid_, cancelled) : std::optional<int>(wait_for(pid_));
  if (!waited) {
    file_.reset();  // removes the partial file
    throw EncodingCancelled(path_ + ": encoding cancelled");
  }
  const int status = *waited;
  if (status == -1 || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    file_.reset();  // removes the partial file
    // Most likely a failed write (a full disk; ffmpeg's own message is above it) or a signal: "lgl: error: ...",
    // exit 1, as the machine's failure, not an "internal error".
    const std::string how = status == -1            ? std::string("cannot wait for it")
                            : WIFSIGNALED(status)   ? "ended by signal " + std::to_string(WTERMSIG(status))
                                                    : "exit status " + std::to_string(WEXITSTATUS(status));
    throw IoError(path_ + ": cannot write: ffmpeg failed (" + how + ")");
  }
  if (frames_ == 0) {  // the caller's mistake
    file_.reset();
    throw std::runtime_error("viz::VideoWriter: " + path_ + ": no frames were added");
  }
}

}  // namespace lgl::viz
