#include "lgl/util/version.hpp"

// Set on this file alone by src/CMakeLists.txt, so that a new commit recompiles one file, not the library.
#ifndef LGL_VERSION
#define LGL_VERSION "unknown"
#endif
#ifndef LGL_GIT_COMMIT
#define LGL_GIT_COMMIT "unknown"
#endif

namespace lgl {

std::string version_text() { return std::string(LGL_VERSION) + " (commit " + LGL_GIT_COMMIT + ")"; }

}  // namespace lgl
