// What the library's tests reach inside an Engine: its batcher, so that a test can force the
// overlap of concurrent identifies that batching is for (IdentifyBatcher::hold_next_batch_until)
// instead of hoping that the scheduler makes their probes meet.
#pragma once

#include "api/engine_impl.hpp"
#include "mpuface/engine.hpp"

namespace mpuface {

struct EngineTesting {
  static api::IdentifyBatcher& batcher(Engine& engine) { return *engine.impl_->batcher; }
};

}  // namespace mpuface
