// Clocks shared by the bench harness, the evaluation, the Engine, the service and the CLI.
#pragma once

#include <chrono>

namespace mpuface {

// Wall time since t0, in ms.
inline double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

inline double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// CPU time of the whole process (every thread, PoCL's device threads included), in ms: on a
// shared machine it stays honest when other work takes a core away and the wall clock stretches.
double process_cpu_ms();

}  // namespace mpuface
