// Where lgl's data files are (the preference library pf1..pf5, example scenes), in a build tree or installed.
#pragma once

#include <string>

namespace lgl {

/// The folder of lgl's data files: the source tree's data/ while it exists (a build tree, or an install made
/// from it), else the installed <prefix>/share/lgl (the prefix lgl was configured with).
[[nodiscard]] std::string data_dir();

/// What data_dir() decides: `source` if it is a directory, else `installed`.
[[nodiscard]] std::string pick_data_dir(const std::string& source, const std::string& installed);

}  // namespace lgl
