// printf-style formatting into a std::string, for report tables (the harness and the
// evaluation reports share it).
#pragma once

#include <string>

namespace mpuface {

std::string format(const char* fmt, ...) __attribute__((format(printf, 1, 2)));

}  // namespace mpuface
