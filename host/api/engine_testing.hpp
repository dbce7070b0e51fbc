// What the library's tests reach inside an Engine: its batcher, so that a test can force the
// overlap of concurrent identifies that batching is for (IdentifyBatcher::hold_next_batch_until)
// instead of hoping that the scheduler makes their probes meet; and the probes' preparation
// settings, which a test may change before any call (e.g. to make the landmark detector fail).
#pragma once

#include "api/engine_impl.hpp"
#include "mpuface/engine.hpp"

namespace mpuface {

struct EngineTesting {
  static api::IdentifyBatcher& batcher(Engine& engine) { return *engine.impl_->batcher; }
  static ProbeSettings& probe_settings(Engine& engine) { return engine.impl_->probe; }
};

}  // namespace mpuface
