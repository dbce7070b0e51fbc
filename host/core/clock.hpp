// Clocks the bench harness and the evaluation share.
#pragma once

namespace mpuface {

// CPU time of the whole process (every thread, PoCL's device threads included), in ms: on a
// shared machine it stays honest when other work takes a core away and the wall clock stretches.
double process_cpu_ms();

}  // namespace mpuface
