#include "lgl/util/files.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <string>
#include <random>
#include <stdexcept>
#include <system_error>

#include <fmt/format.h>

#include "lgl/util/error.hpp"

namespace lgl {
namespace fs = std::filesystem;

namespace {

// All of `fd` up to `max_bytes`; InputError "<name>: cannot read: ..." on a read error or a longer input.
std::string read_all(int fd, const std::string& name, std::size_t max_bytes) {
  const auto too_large = [&] {
    return InputError(fmt::format("{}: cannot read: larger than {} MiB, the limit of an input", name, max_bytes >> 20));
  };
  std::string text;
  struct stat st {};
  if (::fstat(fd, &st) == 0 && S_ISREG(st.st_mode)) {
    if (static_cast<std::uintmax_t>(st.st_size) > max_bytes) throw too_large();
    text.reserve(static_cast<std::size_t>(st.st_size));
  }
  // read(2) rather than a stream: an istreambuf_iterator ends silently on a read error (EISDIR) and the input
  // would look empty; and /dev/zero must end in this error, not in std::bad_alloc.
  char buffer[1 << 16];
  for (;;) {
    const ssize_t n = ::read(fd, buffer, sizeof buffer);
    if (n == 0) return text;
    if (n < 0) {
      if (errno == EINTR) continue;
      throw InputError(fmt::format("{}: cannot read: {}", name, std::strerror(errno)));
    }
    if (text.size() + static_cast<std::size_t>(n) > max_bytes) throw too_large();
    text.append(buffer, static_cast<std::size_t>(n));
  }
}

}  // namespace

void FileDescriptor::reset(int fd) {
  if (fd_ >= 0) ::close(fd_);
  fd_ = fd;
}

std::string read_file(const std::string& path, std::size_t max_bytes) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw InputError(fmt::format("{}: cannot read: is a directory", path));
  const FileDescriptor fd(::open(path.c_str(), O_RDONLY | O_CLOEXEC));
  if (fd.get() < 0) throw InputError(fmt::format("{}: cannot read: {}", path, std::strerror(errno)));
  return read_all(fd.get(), path, max_bytes);
}

std::string input_name(const std::string& path) { return path == "-" ? "<stdin>" : path; }

std::string read_input(const std::string& path, std::size_t max_bytes) {
  if (path != "-") return read_file(path, max_bytes);
  return read_all(STDIN_FILENO, "<stdin>", max_bytes);
}

namespace {

// The file that writing `path` replaces: `path` itself, or the end of a symbolic link's chain. A dangling link
// is followed by hand, each target relative to its link's folder (weakly_canonical stops at a missing target,
// and the link itself was replaced by a regular file).
std::string output_target(const std::string& path) {
  std::error_code ec;
  if (!fs::is_symlink(fs::symlink_status(path, ec))) return path;
  if (fs::exists(path, ec)) {
    const fs::path resolved = fs::weakly_canonical(path, ec);
    return ec ? path : resolved.string();
  }
  fs::path p = path;
  for (int hops = 0; fs::is_symlink(fs::symlink_status(p, ec)); ++hops) {
    const fs::path to = fs::read_symlink(p, ec);
    if (ec || hops == 40)  // 40: the kernel's own limit (ELOOP)
      throw InputError(fmt::format("{}: cannot write: {}", path, ec ? ec.message() : "too many levels of symbolic links"));
    p = to.is_absolute() ? to : p.parent_path() / to;
  }
  return p.string();
}

// A failed write of `path`'s, with errno `err`: the machine's (a full disk), exit 1.
[[noreturn]] void throw_io_error(const std::string& path, int err) {
  throw IoError(fmt::format("{}: cannot write: {}", path, std::strerror(err)));
}

// A failed open or create: the user's path or permissions (exit 2) or the machine (a full disk, too many open
// files: exit 1, not "bad input").
[[noreturn]] void throw_cannot_write(const std::string& message, int err) {
  switch (err) {
    case EACCES: case EPERM: case EROFS: case ENOENT: case ENOTDIR: case EISDIR: case ENAMETOOLONG: case ELOOP:
    case EEXIST: case ENXIO: case ETXTBSY:
      throw InputError(message);
    default:
      throw IoError(message);
  }
}
// The same for `path` with errno's text.
[[noreturn]] void throw_cannot_create(const std::string& path, int err) {
  throw_cannot_write(fmt::format("{}: cannot write: {}", path, std::strerror(err)), err);
}

// True if `target` is written in place: a device or FIFO (/dev/null, /proc/self/fd/1 behind /dev/stdout);
// renaming onto it would replace the device, or detach the file a caller holds open.
bool written_in_place(const std::string& target) {
  std::error_code ec;
  const fs::file_status st = fs::status(target, ec);
  return (fs::exists(st) && !fs::is_regular_file(st)) || target.rfind("/proc/", 0) == 0;
}

// check_output_path for `path`, whose file is `target`; `probe`: also create and remove a file in the folder.
// Returns whether `target` is written in place (written_in_place).
bool check_output(const std::string& path, const std::string& target, bool probe) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw InputError(fmt::format("{}: cannot write: is a directory", path));
  const std::string via = target == path ? "" : fmt::format(" (the target of the link '{}')", path);
  const fs::path folder = fs::path(target).parent_path();
  fs::path prefix;
  for (const fs::path& part : folder) {  // the first component that is missing or no folder is the one to name
    prefix /= part;
    const fs::file_status st = fs::status(prefix, ec);
    if (ec && ec != std::errc::no_such_file_or_directory)  // e.g. a folder on the way that may not be searched
      throw InputError(fmt::format("{}: cannot write: '{}': {}", path, prefix.string(), ec.message()));
    if (!fs::exists(st))
      throw InputError(fmt::format("{}: cannot write: folder '{}'{} does not exist", path, folder.string(), via));
    if (!fs::is_directory(st))
      throw InputError(fmt::format("{}: cannot write: '{}' is not a directory", path, prefix.string()));
  }
  if (written_in_place(target)) {
    if (fs::exists(target, ec) && ::access(target.c_str(), W_OK) != 0)
      throw InputError(fmt::format("{}: cannot write: {}", path, std::strerror(errno)));
    return true;
  }
  if (!probe) return false;
  // A file created and removed at once: access(W_OK) says yes to root in a folder where no file can be made
  // (/sys), and a run must not find a read-only folder only when it writes its results.
  // a short name of its own, so that a long file name that fits is not refused for the probe's
  std::string name = (folder / ".lgl-probe.XXXXXX").string();
  const int fd = ::mkstemp(name.data());
  if (fd < 0) {
    const int err = errno;
    throw_cannot_write(fmt::format("{}: cannot write: folder '{}'{}: {}", path, folder.empty() ? "." : folder.string(),
                                   via, std::strerror(err)), err);
  }
  ::close(fd);
  ::unlink(name.c_str());
  return false;
}

}  // namespace

void check_output_path(const std::string& path) {
  // our own stdout or stderr is written through its descriptor (write_file_atomically): no file is created
  if (standard_stream_fd(path) >= 0) return;
  check_output(path, output_target(path), /*probe=*/true);
}

CreatedDirectories::CreatedDirectories(const std::string& dir) {
  std::error_code ec;
  // The folders the kernel would make: "a/./sub" and "a/x/../sub" are "a/sub" (removing "a/./sub/." failed
  // and left "a"), and "link/../sub" is "sub" beside the link's target, not beside the link.
  fs::path p0 = fs::weakly_canonical(fs::absolute(dir, ec), ec);
  if (ec) p0 = fs::path(dir).lexically_normal();
  while (!p0.has_filename() && p0.has_relative_path()) p0 = p0.parent_path();  // "out/demo/" is "out/demo"
  for (fs::path p = p0; !p.empty() && !fs::exists(fs::symlink_status(p, ec)); p = p.parent_path()) {
    created_.push_back(p);
    if (p == p.parent_path()) break;
  }
  ec.clear();
  fs::create_directories(p0, ec);  // the resolved form: "a/w/../s" made "a/w" too, which the list above lacks
  if (ec) {
    const std::string why = ec.message();
    remove_created();  // what it made before failing
    throw InputError(fmt::format("cannot create directory '{}': {}", dir, why));
  }
}

CreatedDirectories::~CreatedDirectories() { remove_created(); }

void CreatedDirectories::remove_created() {
  for (const fs::path& p : created_) {
    std::error_code ec;
    if (!fs::is_directory(fs::symlink_status(p, ec))) return;  // replaced meanwhile: not ours any more
    if (!fs::remove(p, ec)) return;  // not empty: neither are its parents
  }
  created_.clear();
}

namespace {

// Removes the temporaries "<target><suffix>.<pid>.<6 hex digits>" (or "...<pid>", of an older lgl) that no
// writer holds any more: left by a process killed
// before its destructor ran (SIGKILL, SIGINT). A writer holds an flock on its temporary (AtomicFile), so a
// temporary whose lock can be taken is orphaned, whichever host or PID namespace wrote it; and the pid must
// not run here (a temporary of an older lgl that took no lock). Only regular files, never links or folders.
void remove_stale_temporaries(const std::string& target, std::string_view suffix) {
  const fs::path t(target);
  const std::string prefix = t.filename().string() + std::string(suffix) + ".";
  std::error_code ec;
  const fs::path folder = t.has_parent_path() ? t.parent_path() : fs::path(".");
  for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.size() <= prefix.size() || name.compare(0, prefix.size(), prefix) != 0) continue;
    std::string digits = name.substr(prefix.size());
    if (const auto dot = digits.find('.'); dot != std::string::npos) {
      const std::string tag = digits.substr(dot + 1);
      if (tag.size() != 6 || tag.find_first_not_of("0123456789abcdef") != std::string::npos) continue;
      digits.resize(dot);
    }
    if (digits.empty() || digits.size() > 9 || digits.find_first_not_of("0123456789") != std::string::npos) continue;
    std::error_code type_ec;
    if (!fs::is_regular_file(fs::symlink_status(it->path(), type_ec))) continue;
    const pid_t pid = static_cast<pid_t>(std::stol(digits));
    if (pid == ::getpid() || ::kill(pid, 0) == 0 || errno != ESRCH) continue;
    const int fd = ::open(it->path().c_str(), O_RDONLY | O_NOFOLLOW | O_CLOEXEC);
    if (fd < 0) continue;
    if (::flock(fd, LOCK_EX | LOCK_NB) == 0) {
      std::error_code rm_ec;
      fs::remove(it->path(), rm_ec);
    }
    ::close(fd);
  }
}

}  // namespace

AtomicFile::AtomicFile(std::string path, std::string_view temp_suffix)
    : path_(std::move(path)), target_(output_target(path_)) {
  // creating the temporary below is the probe
  const bool in_place = check_output(path_, target_, /*probe=*/false);
  write_path_ = target_;
  if (!in_place) {
    remove_stale_temporaries(target_, temp_suffix);
    // A name of its own: the pid, and a random tag, as two processes of one pid in two PID namespaces (two
    // containers on one volume) used to share, and wreck, one temporary. The tag only names a file: no
    // episode draws from it. Created exclusively (never following a planted link), retried on a clash.
    std::random_device entropy;
    for (int attempt = 0; attempt < 100 && lock_fd_ < 0; ++attempt) {
      write_path_ = fmt::format("{}{}.{}.{:06x}", target_, temp_suffix, ::getpid(), entropy() & 0xffffffu);
      // Held while this object lives, so that no other writer takes the temporary for an orphan. write() and
      // append() write through it (a new file would leave the lock on the removed one); a child producer such
      // as ffmpeg opens the same file, which keeps it.
      lock_fd_ = ::open(write_path_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
      if (lock_fd_ < 0 && errno != EEXIST) break;
    }
    // bad input (a read-only folder), not a failure of ffmpeg's found only when it writes its first frame
    if (lock_fd_ < 0) throw_cannot_create(path_, errno);
    ::flock(lock_fd_, LOCK_EX | LOCK_NB);
    // A file replaced keeps its mode (a results file of 0600 stays private), from the first byte on: set
    // after the rename by the caller, it was 0644 in between. Until commit() the owner may also read and
    // write it: a producer that opens write_path() by name (ffmpeg) got EACCES on the temporary of a 0444
    // file; adding the owner's bits gives no one else access.
    struct stat old {};
    if (::stat(target_.c_str(), &old) == 0 && S_ISREG(old.st_mode)) {
      replaced_mode_ = static_cast<int>(old.st_mode & 07777);
      ::fchmod(lock_fd_, static_cast<mode_t>(replaced_mode_) | S_IRUSR | S_IWUSR);
    }
  }
}

AtomicFile::~AtomicFile() {
  if (append_fd_ >= 0 && append_fd_ != lock_fd_) ::close(append_fd_);
  if (!committed_ && temporary()) std::remove(write_path_.c_str());
  if (temporary()) ::close(lock_fd_);
}

void AtomicFile::commit() {
  if (committed_) return;
  committed_ = true;
  if (!temporary()) {
    if (append_fd_ >= 0) {  // a device or FIFO appended to
      const int rc = ::close(append_fd_);
      append_fd_ = -1;
      if (rc != 0) throw_io_error(path_, errno);
    }
    return;
  }
  // A write error that shows only at close (NFS write-back) must stop the rename; closing a duplicate
  // reports it and keeps the lock.
  // The replaced file's exact mode, before the rename: a reader never sees the new file with other bits.
  const int dup_fd = ::dup(lock_fd_);
  if (dup_fd < 0 || ::close(dup_fd) != 0 ||
      (replaced_mode_ >= 0 && ::fchmod(lock_fd_, static_cast<mode_t>(replaced_mode_)) != 0) ||
      std::rename(write_path_.c_str(), target_.c_str()) != 0) {
    const int err = errno;
    std::remove(write_path_.c_str());
    throw_io_error(path_, err);
  }
}

// The descriptor (1 or 2) if `path` is this process's standard output or error (`--trace /dev/stdout`), else -1.
int standard_stream_fd(const std::string& path) {
  struct stat p {}, s {};
  if (::stat(path.c_str(), &p) != 0) return -1;
  for (const int fd : {STDOUT_FILENO, STDERR_FILENO})
    if (::fstat(fd, &s) == 0 && s.st_dev == p.st_dev && s.st_ino == p.st_ino) return fd;
  return -1;
}

int write_all(int fd, std::string_view content) {
  const char* p = content.data();
  std::size_t left = content.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0) {
      if (errno != EINTR) return errno;
      continue;
    }
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  return 0;
}

int AtomicFile::start_writing() {
  if (temporary()) {  // created and locked by the constructor: emptied, if a producer wrote
    if (::ftruncate(lock_fd_, 0) != 0 || ::lseek(lock_fd_, 0, SEEK_SET) != 0) throw_io_error(path_, errno);
    return lock_fd_;
  }
  const int fd = ::open(write_path_.c_str(), O_WRONLY | O_CLOEXEC | O_CREAT | O_TRUNC, 0644);  // a device or FIFO
  if (fd < 0) throw_cannot_create(path_, errno);
  return fd;
}

void AtomicFile::append(std::string_view content) {
  if (append_fd_ < 0) append_fd_ = start_writing();
  if (const int err = write_all(append_fd_, content); err != 0) throw_io_error(path_, err);
}

void AtomicFile::write(std::string_view content, bool durable) {
  const int fd = start_writing();
  int err = write_all(fd, content);
  // fsync on a device or FIFO may fail with EINVAL; only a regular file needs it
  if (err == 0 && durable && temporary() && ::fsync(fd) != 0) err = errno;
  if (!temporary() && ::close(fd) != 0 && err == 0) err = errno;
  if (err != 0) throw_io_error(path_, err);
}

void write_file_atomically(const std::string& path, std::string_view content, bool durable) {
  // Our own stdout (even when it is redirected to a regular file): through its descriptor, after what the
  // program printed so far, so that the two do not overwrite each other at separate offsets.
  if (const int std_fd = standard_stream_fd(path); std_fd >= 0) {
    std::cout.flush();
    std::cerr.flush();
    if (const int err = write_all(std_fd, content); err != 0) throw_io_error(path, err);
    return;
  }
  AtomicFile file(path);
  file.write(content, durable);
  file.commit();
  if (durable && file.temporary()) {
    // The rename is durable only once the folder is: rows appended to the new file after a crash that lost
    // the rename would go with it.
    const fs::path folder = fs::path(file.target()).parent_path();
    const int dir = ::open(folder.empty() ? "." : folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (dir >= 0) {
      const int rc = ::fsync(dir);
      const int fsync_err = errno;
      ::close(dir);
      if (rc != 0 && fsync_err != EINVAL)  // some file systems cannot sync a folder
        throw IoError(fmt::format("{}: cannot sync its folder: {}", path, std::strerror(fsync_err)));
    }
  }
}

}  // namespace lgl
