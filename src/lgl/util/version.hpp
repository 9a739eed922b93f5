// Which lgl this is: for `lgl --version` and the header of experiment results files.
#pragma once

#include <string>

namespace lgl {

/// The project version (CMake's project(VERSION)) and the git commit the build was made from ("+dirty" with
/// uncommitted changes to tracked files, "unknown" outside a git checkout): "0.1.0 (commit 3bcb4a3c1d2e)".
[[nodiscard]] std::string version_text();

}  // namespace lgl
