#include "lgl/util/version.hpp"

// Set on this file alone by src/CMakeLists.txt, so that a change of version recompiles one file, not the
// library. The commit is read when CMake configures: a build after later commits (without a new configure)
// still names the older one.
#ifndef LGL_VERSION
#define LGL_VERSION "unknown"
#endif
#ifndef LGL_GIT_COMMIT
#define LGL_GIT_COMMIT "unknown"
#endif

namespace lgl {

std::string version_text() { return std::string(LGL_VERSION) + " (commit " + LGL_GIT_COMMIT + ")"; }

}  // namespace lgl
