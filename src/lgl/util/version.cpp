#include "lgl/util/version.hpp"

// LGL_VERSION is set on this file alone by src/CMakeLists.txt; lgl_commit.h is written on every build
// (src/lgl/util/write_commit.cmake), so that a new commit recompiles this file, not the library.
#include "lgl_commit.h"
#ifndef LGL_VERSION
#define LGL_VERSION "unknown"
#endif

namespace lgl {

std::string version_text() { return std::string(LGL_VERSION) + " (commit " + LGL_GIT_COMMIT + ")"; }

}  // namespace lgl
