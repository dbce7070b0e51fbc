// MPUFACE_VERSION and MPUFACE_GIT_DESCRIBE come from CMake (the top CMakeLists.txt).
#include "mpuface/engine.hpp"

namespace mpuface {

const char* version_string() noexcept {
  return MPUFACE_VERSION " (" MPUFACE_GIT_DESCRIBE ")";
}

}  // namespace mpuface
