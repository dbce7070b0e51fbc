// printf-style formatting into a std::string, for report tables (the harness and the
// evaluation reports share it) and messages.
#pragma once

#include <string>

namespace mpuface {

std::string format(const char* fmt, ...) __attribute__((format(printf, 1, 2)));

// v with `digits` decimals ("%.*f"), for messages.
inline std::string fixed(double v, int digits) {
  return format("%.*f", digits, v);
}

}  // namespace mpuface
