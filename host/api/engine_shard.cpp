#include "api/engine_shard.hpp"

#include <algorithm>
#include <shared_mutex>

namespace mpuface {

PreparedProbe EngineShard::prepare(Engine& e, const Scan& probe, const std::string& name) {
  return e.impl_->prepare(probe, name);
}

EnrollResult EngineShard::build(Engine& e, const Scan& scan, const std::string& subject,
                                const std::string& name) {
  return e.impl_->build_enrollment(scan, subject, name);
}

Enrollment EngineShard::commit(Engine& e, EnrollResult r, const std::string& subject,
                               const std::string& name) {
  return e.impl_->commit_enrollment(std::move(r), subject, name);
}

void EngineShard::refresh(Engine& e) {
  e.impl_->refresh_checked();
}

std::vector<std::vector<Candidate>> EngineShard::identify(Engine& e,
                                                          const std::vector<ProbeFrames>& probes,
                                                          std::size_t top_k,
                                                          ShardExchange& exchange) {
  Engine::Impl& m = *e.impl_;
  IdentifySettings settings = m.identify;
  settings.top_k = top_k;
  std::shared_lock<api::WriterFirstMutex> lock(m.match_mutex);
  return identify_batch_sharded(*m.matcher, m.current->index, probes, settings, exchange);
}

void EngineShard::decide(Engine& e, const std::vector<Candidate>& ranked, std::size_t k,
                         IdentifyResult& out) {
  e.impl_->decide(ranked, k, out);
}

std::optional<Verification> EngineShard::verify(Engine& e, const ProbeFrames& frames,
                                                const std::string& subject, bool& calibrated) {
  return e.impl_->verify_prepared(frames, subject, calibrated);
}

std::size_t EngineShard::top_k_for(const Engine& e, std::size_t k) {
  if (k == 0) return 0;
  return std::max(k, e.impl_->identify.probe_norm.others + 1);
}

}  // namespace mpuface
