// Input files read whole and output files that appear complete or not at all, with errors naming the file.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace lgl {

/// The most read_file and read_input read by default [bytes] (64 MiB): far above any config, scenario or
/// preference file, and a mistaken input (/dev/zero, a huge file) is an input error, not std::bad_alloc.
inline constexpr std::size_t kMaxInputBytes = std::size_t{64} << 20;

/// An open file descriptor, closed when replaced or destroyed, so that an early return or an exception leaks
/// none (a refused run, a failed read).
class FileDescriptor {
 public:
  FileDescriptor() = default;
  explicit FileDescriptor(int fd) : fd_(fd) {}
  ~FileDescriptor() { reset(); }
  FileDescriptor(const FileDescriptor&) = delete;
  FileDescriptor& operator=(const FileDescriptor&) = delete;
  /// Closes the one held (if any) and holds `fd` (-1: none).
  void reset(int fd = -1);
  [[nodiscard]] int get() const { return fd_; }

 private:
  int fd_ = -1;
};

/// The content of the file at `path`. Throws InputError "<path>: cannot read: <reason>" if it does not
/// exist, is a directory, cannot be read or holds more than `max_bytes`.
std::string read_file(const std::string& path, std::size_t max_bytes = kMaxInputBytes);

/// How messages name an input path: "<stdin>" for "-", else the path itself.
[[nodiscard]] std::string input_name(const std::string& path);

/// Like read_file, but "-" reads standard input to its end ("<stdin>: cannot read: <reason>" if that fails,
/// e.g. when standard input is a directory, or it holds more than `max_bytes`).
std::string read_input(const std::string& path, std::size_t max_bytes = kMaxInputBytes);

/// Throws InputError naming `path` if it cannot become an output file: it is a directory, a folder on its
/// way is missing or is no directory, or no file can be created in its folder (no permission, a read-only
/// file system); a device or FIFO must be writable. A symbolic link is checked where it points (a dangling
/// one too, see AtomicFile). For checking outputs before a long run; AtomicFile checks the same.
void check_output_path(const std::string& path);

/// Creates the directory `dir` and its missing parents; unless keep() is called, the destructor removes again
/// those it created that are empty by then, deepest first, so that a run that fails or is interrupted leaves
/// no empty folders behind (and never removes one it did not create). Throws InputError "cannot create
/// directory '<dir>': <reason>" (having removed what it created).
class CreatedDirectories {
 public:
  explicit CreatedDirectories(const std::string& dir);
  ~CreatedDirectories();
  CreatedDirectories(const CreatedDirectories&) = delete;
  CreatedDirectories& operator=(const CreatedDirectories&) = delete;
  void keep() { created_.clear(); }

 private:
  void remove_created();
  std::vector<std::filesystem::path> created_;  ///< deepest first
};

/// An output file written under a temporary name (unique per process) and renamed into place by commit(),
/// so a reader sees the old file or the complete new one, with the old one's mode (a new file gets 0644 less
/// the umask). Until commit() the temporary has that mode plus the owner's read and write bits, so that a
/// producer can open write_path() by name (ffmpeg, when a read-only GIF is replaced); commit() sets the old
/// mode exactly, before the rename. A symbolic link stays: its target is replaced (a
/// dangling link's target, resolved relative to the link's folder, is created).
/// A device or FIFO (/dev/null; /dev/stdout's /proc/self/fd/1) is written in place: renaming onto it would
/// replace the device. Without commit(), the destructor removes the temporary file.
class AtomicFile {
 public:
  /// Throws InputError naming `path` if it is a directory, its folder does not exist or the temporary cannot
  /// be created there for the path's or the permissions' sake; IoError if the machine is at fault
  /// (a full disk, too many open files).
  explicit AtomicFile(std::string path, std::string_view temp_suffix = ".tmp");
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  const std::string& path() const { return path_; }
  /// The file that commit() replaces: `path`, or the target of a symbolic link `path`.
  const std::string& target() const { return target_; }
  /// Where the producer writes: a temporary beside target(), or target() itself for a device or FIFO.
  const std::string& write_path() const { return write_path_; }
  /// True if written through a temporary beside target() (not in place: a device or FIFO).
  [[nodiscard]] bool temporary() const { return lock_fd_ >= 0; }
  /// Writes all of `content` to write_path() (`durable`: and fsyncs a temporary). Throws InputError naming
  /// `path` if it cannot be opened, IoError for a failed write (a full disk).
  void write(std::string_view content, bool durable = false);
  /// Appends `content` to write_path(), which the first call creates as write() does and which stays open
  /// until commit() or destruction: for an output too large to hold in memory (a long trace). Not mixed
  /// with write(). Throws as write() does.
  void append(std::string_view content);
  /// Moves the written file into place. Throws IoError naming `path` if that fails (an I/O
  /// failure, not bad input).
  void commit();

 private:
  std::string path_;
  std::string target_;
  std::string write_path_;
  bool committed_ = false;
  /// The descriptor write() and append() write to: the locked temporary, emptied, or a device opened.
  [[nodiscard]] int start_writing();
  int append_fd_ = -1;  ///< write_path() while append() writes to it
  int lock_fd_ = -1;  ///< an flock on the temporary while this object lives (see remove_stale_temporaries)
  int replaced_mode_ = -1;  ///< the mode of the file replaced, set by commit(); -1: a new file
};

/// The descriptor (1 or 2) if `path` is this process's standard output or error (`--trace /dev/stdout`, also
/// when it is redirected to a file), else -1.
int standard_stream_fd(const std::string& path);

/// Writes all of `content` to the open descriptor `fd` (retrying short writes and EINTR); 0, or the errno of
/// the failure.
int write_all(int fd, std::string_view content);

/// Writes `content` to `path` through an AtomicFile; `durable`: fsync before the rename and of the folder
/// after it, so the file survives a machine crash too. This process's own stdout or stderr
/// (`--trace /dev/stdout`) is written through its descriptor, after what was printed so far. Throws InputError naming `path` for a bad path
/// (a directory, a missing folder, no permission) and IoError for a failed write (a full disk);
/// nothing is left behind.
void write_file_atomically(const std::string& path, std::string_view content, bool durable = false);

}  // namespace lgl
