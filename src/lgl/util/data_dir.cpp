#include "lgl/util/data_dir.hpp"

#include <filesystem>
#include <system_error>

namespace lgl {

std::string pick_data_dir(const std::string& source, const std::string& installed) {
  // The source tree first: a developer's edits there must count, even with an older install on the machine.
  std::error_code ec;
  return std::filesystem::is_directory(source, ec) ? source : installed;
}

std::string data_dir() { return pick_data_dir(LGL_SOURCE_DATA_DIR, LGL_INSTALL_DATA_DIR); }

}  // namespace lgl
