// MPUFACE_VERSION comes from CMake (the top CMakeLists.txt), MPUFACE_GIT_DESCRIBE from the header
// cmake/git_describe.cmake writes at every build.
#include "mpuface/engine.hpp"

#include "mpuface_git_describe.h"  // MPUFACE_GIT_DESCRIBE, generated at build time

namespace mpuface {

const char* version_string() noexcept {
  return MPUFACE_VERSION " (" MPUFACE_GIT_DESCRIBE ")";
}

}  // namespace mpuface
