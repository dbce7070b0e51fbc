// What the service's routes call: the five operations of an Engine (mpuface/engine.hpp), with
// its contract (thread-safe, no exception, a Status). EngineBackend forwards to one Engine; a
// sharded service (the CLI's `serve --shards`) puts its ranks behind the same calls.
#pragma once

#include <string>

#include "mpuface/engine.hpp"

namespace mpuface::service {

class Backend {
 public:
  virtual ~Backend() = default;
  virtual Status enroll(const Scan& scan, const std::string& subject, Enrollment& out,
                        const std::string& source_name) = 0;
  virtual Status remove(const std::string& subject, std::size_t* templates_removed) = 0;
  virtual Status identify(const Scan& probe, std::size_t k, IdentifyResult& out,
                          const std::string& source_name) = 0;
  virtual Status verify(const Scan& probe, const std::string& subject, VerifyResult& out,
                        const std::string& source_name) = 0;
  virtual EngineStats stats() const = 0;
};

class EngineBackend final : public Backend {
 public:
  explicit EngineBackend(Engine& engine) : engine_(engine) {}
  Status enroll(const Scan& scan, const std::string& subject, Enrollment& out,
                const std::string& source_name) override {
    return engine_.enroll(scan, subject, out, source_name);
  }
  Status remove(const std::string& subject, std::size_t* templates_removed) override {
    return engine_.remove(subject, templates_removed);
  }
  Status identify(const Scan& probe, std::size_t k, IdentifyResult& out,
                  const std::string& source_name) override {
    return engine_.identify(probe, k, out, source_name);
  }
  Status verify(const Scan& probe, const std::string& subject, VerifyResult& out,
                const std::string& source_name) override {
    return engine_.verify(probe, subject, out, source_name);
  }
  EngineStats stats() const override { return engine_.stats(); }

 private:
  Engine& engine_;
};

}  // namespace mpuface::service
