// The C ABI's results (mpuface.h): the identify result's one block, the quality record, and the
// calling thread's last error and last quality.
#include <algorithm>
#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <new>
#include <optional>
#include <string>
#include <utility>

#include "api/c_api_glue.hpp"

namespace mpuface::c_api {

namespace {

thread_local std::string last_error;
thread_local std::optional<AcquisitionQuality> last_quality;

// The method's name with static storage, as mpuface_quality hands it out.
const char* method_literal(const std::string& method) {
  for (const char* known : {"hk", "fallback", "reference"}) {
    if (method == known) return known;
  }
  return "none";
}

mpuface_quality c_quality(const AcquisitionQuality& q) {
  mpuface_quality out{};
  out.struct_size = sizeof(mpuface_quality);
  out.landmark_method = method_literal(q.landmark_method);
  out.landmark_confidence = q.landmark_confidence;
  out.fallback_used = q.fallback_used ? 1 : 0;
  out.face_located = q.face_located ? 1 : 0;
  out.location_confidence = q.location_confidence;
  out.spacing_mm = q.spacing_mm;
  out.depth_step_mm = q.depth_step_mm;
  out.noise_mm = q.noise_mm;
  out.points = q.points;
  out.weak = q.weak ? 1 : 0;
  return out;
}

std::size_t aligned(std::size_t at, std::size_t alignment) {
  return (at + alignment - 1) / alignment * alignment;
}

// The first version's fields end with weak.
constexpr std::size_t kQualityV1Size = offsetof(mpuface_quality, weak) + sizeof(int);

}  // namespace

mpuface_status fail(mpuface_status code, std::string message) {
  last_error = std::move(message);
  return code;
}

void remember_quality(const AcquisitionQuality* q) {
  last_quality = q ? std::optional<AcquisitionQuality>(*q) : std::nullopt;
}

mpuface_identify_result* pack(const IdentifyResult& r) {
  const std::size_t quality_at = aligned(sizeof(mpuface_identify_result), alignof(mpuface_quality));
  const std::size_t cand_at =
      aligned(quality_at + sizeof(mpuface_quality), alignof(mpuface_candidate));
  std::size_t text_at = cand_at + r.candidates.size() * sizeof(mpuface_candidate);
  std::size_t total = text_at;
  for (const RankedCandidate& c : r.candidates) total += c.subject.size() + 1;
  char* block = static_cast<char*>(std::malloc(total));
  if (block == nullptr) throw std::bad_alloc();
  auto* out = new (block) mpuface_identify_result{};
  out->count = r.candidates.size();
  out->candidates =
      out->count == 0 ? nullptr : reinterpret_cast<mpuface_candidate*>(block + cand_at);
  out->templates = r.templates;
  out->batch_probes = r.batch_probes;
  out->total_ms = r.total_ms;
  out->prepare_ms = r.prepare_ms;
  out->queue_ms = r.queue_ms;
  out->match_ms = r.match_ms;
  out->quality = new (block + quality_at) mpuface_quality(c_quality(r.quality));
  out->mate_found = r.mate_found ? 1 : 0;
  out->decision_score = r.decision_score;
  out->decision_threshold = r.decision_threshold;
  out->calibrated = r.calibrated ? 1 : 0;
  out->frames = r.frames;
  for (std::size_t i = 0; i < r.candidates.size(); ++i) {
    const RankedCandidate& c = r.candidates[i];
    char* text = block + text_at;
    std::memcpy(text, c.subject.c_str(), c.subject.size() + 1);
    text_at += c.subject.size() + 1;
    new (&out->candidates[i])
        mpuface_candidate{c.rank, text, c.template_id, c.score, c.mse_mm2, c.inlier_fraction};
  }
  return out;
}

}  // namespace mpuface::c_api

extern "C" {

const char* mpuface_last_error(void) {
  return mpuface::c_api::last_error.c_str();
}

mpuface_status mpuface_last_quality(mpuface_quality* out) {
  using namespace mpuface::c_api;
  return guarded("mpuface_last_quality", {{out, "out"}}, [&] {
    if (out->struct_size < kQualityV1Size) {
      return fail(MPUFACE_INVALID_ARGUMENT,
                  "mpuface_last_quality: out->struct_size is " + std::to_string(out->struct_size) +
                      ", less than this version's first fields (" + std::to_string(kQualityV1Size) +
                      " bytes): set it to sizeof(mpuface_quality)");
    }
    if (!last_quality) {
      return fail(MPUFACE_NOT_FOUND,
                  "mpuface_last_quality: this thread's last enroll, identify or verify call failed "
                  "or there was none");
    }
    mpuface_quality q = c_quality(*last_quality);
    const std::size_t n = std::min(out->struct_size, sizeof q);
    q.struct_size = n;
    std::memcpy(out, &q, n);
    return MPUFACE_OK;
  });
}

void mpuface_identify_result_free(mpuface_identify_result* result) {
  std::free(result);
}

}  // extern "C"
