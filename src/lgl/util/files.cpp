#include "lgl/util/files.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <system_error>

#include <fmt/format.h>

#include "lgl/util/error.hpp"

namespace lgl {
namespace fs = std::filesystem;

std::string read_file(const std::string& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw InputError(fmt::format("{}: cannot read: is a directory", path));
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(fmt::format("{}: cannot read: {}", path, std::strerror(errno)));
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw InputError(fmt::format("{}: cannot read: {}", path, std::strerror(errno)));
  return text;
}

void check_output_path(const std::string& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw InputError(fmt::format("{}: cannot write: is a directory", path));
  const fs::path folder = fs::path(path).parent_path();
  if (!folder.empty() && !fs::is_directory(folder, ec))
    throw InputError(fmt::format("{}: cannot write: folder '{}' does not exist", path, folder.string()));
}

AtomicFile::AtomicFile(std::string path, std::string_view temp_suffix) : path_(std::move(path)) {
  check_output_path(path_);
  std::error_code ec;
  const fs::file_status st = fs::status(path_, ec);
  write_path_ = fs::exists(st) && !fs::is_regular_file(st) ? path_ : path_ + std::string(temp_suffix);
}

AtomicFile::~AtomicFile() {
  if (!committed_ && write_path_ != path_) std::remove(write_path_.c_str());
}

void AtomicFile::commit() {
  if (committed_) return;
  if (write_path_ != path_ && std::rename(write_path_.c_str(), path_.c_str()) != 0) {
    const int err = errno;
    std::remove(write_path_.c_str());
    committed_ = true;
    throw InputError(fmt::format("{}: cannot write: {}", path_, std::strerror(err)));
  }
  committed_ = true;
}

void write_file_atomically(const std::string& path, std::string_view content, bool durable) {
  AtomicFile file(path);
  const int fd = ::open(file.write_path().c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw InputError(fmt::format("{}: cannot write: {}", path, std::strerror(errno)));
  const char* p = content.data();
  std::size_t left = content.size();
  int err = 0;
  while (left > 0 && err == 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0) {
      if (errno != EINTR) err = errno;
      continue;
    }
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  // fsync on a device or FIFO may fail with EINVAL; only a regular file needs it
  if (err == 0 && durable && file.write_path() != path && ::fsync(fd) != 0) err = errno;
  if (::close(fd) != 0 && err == 0) err = errno;
  if (err != 0) throw InputError(fmt::format("{}: cannot write: {}", path, std::strerror(err)));
  file.commit();
}

}  // namespace lgl
