// The C ABI (mpuface.h) over the C++ Engine. This is the last boundary: every function catches
// everything, turns it into a status and keeps the message in a thread-local string, so that no
// exception and no abort reaches a C caller.
#include <cstddef>
#include <initializer_list>
#include <memory>
#include <string>
#include <string_view>
#include <utility>

#include "api/c_api_glue.hpp"
#include "mpuface/engine.hpp"
#include "mpuface/mpuface.h"

struct mpuface_engine {
  std::unique_ptr<mpuface::Engine> engine;
  std::size_t max_points = 0;  // the points variants refuse larger arrays before copying them
};

namespace {

using mpuface::Status;
using mpuface::StatusCode;
using mpuface::c_api::Arg;
using mpuface::c_api::fail;
using mpuface::c_api::finish;
using mpuface::c_api::guarded;
using mpuface::c_api::remember_quality;

// The C enum is a copy of StatusCode; a value added to one must be added to the other.
static_assert(MPUFACE_OK == static_cast<int>(StatusCode::kOk));
static_assert(MPUFACE_REFUSED_INPUT == static_cast<int>(StatusCode::kRefusedInput));
static_assert(MPUFACE_NO_LANDMARKS == static_cast<int>(StatusCode::kNoLandmarks));
static_assert(MPUFACE_NOT_FOUND == static_cast<int>(StatusCode::kNotFound));
static_assert(MPUFACE_CORRUPT_GALLERY == static_cast<int>(StatusCode::kCorruptGallery));
static_assert(MPUFACE_DEVICE_ERROR == static_cast<int>(StatusCode::kDeviceError));
static_assert(MPUFACE_INVALID_ARGUMENT == static_cast<int>(StatusCode::kInvalidArgument));
static_assert(MPUFACE_IO_ERROR == static_cast<int>(StatusCode::kIoError));
static_assert(MPUFACE_INTERNAL == static_cast<int>(StatusCode::kInternal));

// The first version's fields end with max_preparations; a caller's struct_size below that is
// not a struct from mpuface_settings_init (or from a header older than the field).
constexpr std::size_t kSettingsV1Size =
    offsetof(mpuface_settings, max_preparations) + sizeof(std::size_t);

mpuface::EngineSettings engine_settings(const mpuface_settings* s) {
  mpuface::EngineSettings out;
  if (s == nullptr) return out;
  if (s->struct_size < kSettingsV1Size) {
    throw mpuface::Error(mpuface::ErrorKind::kUsage,
                         "settings.struct_size is " + std::to_string(s->struct_size) +
                             ", less than this version's first fields (" +
                             std::to_string(kSettingsV1Size) +
                             " bytes): fill the settings with mpuface_settings_init");
  }
  // Fields added after the first version are read only when s->struct_size covers them.
  if (s->matcher != nullptr && s->matcher[0] != '\0') out.matcher = s->matcher;
  if (s->device != nullptr) out.device = s->device;
  out.threads = s->threads;
  out.create = s->create != 0;
  out.verify_threshold = s->verify_threshold;
  out.max_points = s->max_points;
  out.max_batch = s->max_batch;
  out.batch_window_ms = s->batch_window_ms;
  out.rerank = s->rerank;
  out.max_preparations = s->max_preparations;
  return out;
}

// A scan given as bytes: the parser's refusal (naming "<bytes>" and where) becomes the status.
mpuface_status scan_from_bytes(const void* bytes, std::size_t size, const char* format,
                               mpuface::Scan& out) {
  const std::string_view view(static_cast<const char*>(bytes), size);
  return finish(mpuface::parse_scan_bytes(view, format == nullptr ? "" : format, "<bytes>", out));
}

// A scan given as bare arrays. Non-finite values and too few points are the Engine's to refuse,
// with the same messages as for files; only an array too long to copy is refused here.
mpuface_status scan_from_points(const mpuface_engine* engine, const float* xyz,
                                const float* normals, std::size_t n, mpuface::Scan& out) {
  if (n > engine->max_points) {
    return fail(MPUFACE_REFUSED_INPUT, "<points>: " + std::to_string(n) +
                                           " points, more than the limit of " +
                                           std::to_string(engine->max_points));
  }
  out.points.resize(n);
  for (std::size_t i = 0; i < n; ++i) out.points[i] = {xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]};
  if (normals != nullptr) {
    out.normals.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      out.normals[i] = {normals[3 * i], normals[3 * i + 1], normals[3 * i + 2]};
    }
  }
  return MPUFACE_OK;
}

// The guard of the calls that prepare a scan: the thread's last quality is cleared first, and set
// again only when the call succeeds (mpuface_last_quality).
template <typename Body>
mpuface_status scan_call(const char* function, std::initializer_list<Arg> args,
                         Body&& body) noexcept {
  remember_quality(nullptr);
  return guarded(function, args, std::forward<Body>(body));
}

mpuface_status enroll_scan(mpuface_engine* engine, const char* subject, const mpuface::Scan& scan,
                           const std::string& name, int64_t* template_id) {
  mpuface::Enrollment enrollment;
  const mpuface_status status = finish(engine->engine->enroll(scan, subject, enrollment, name));
  if (status == MPUFACE_OK) {
    *template_id = enrollment.template_id;
    remember_quality(&enrollment.quality);
  }
  return status;
}

mpuface_status identify_scan(mpuface_engine* engine, const mpuface::Scan& scan, std::size_t k,
                             const std::string& name, mpuface_identify_result** out) {
  mpuface::IdentifyResult result;
  const mpuface_status status = finish(engine->engine->identify(scan, k, result, name));
  if (status == MPUFACE_OK) {
    *out = mpuface::c_api::pack(result);
    remember_quality(&result.quality);
  }
  return status;
}

mpuface_status verify_scan(mpuface_engine* engine, const char* subject, const mpuface::Scan& scan,
                           const std::string& name, mpuface_verify_result* out) {
  mpuface::VerifyResult r;
  const mpuface_status status = finish(engine->engine->verify(scan, subject, r, name));
  if (status == MPUFACE_OK) {
    *out =
        mpuface_verify_result{r.score, r.threshold, r.accepted ? 1 : 0, r.template_id, r.total_ms};
    remember_quality(&r.quality);
  }
  return status;
}

}  // namespace

extern "C" {

const char* mpuface_version(void) {
  return mpuface::version_string();
}

const char* mpuface_status_name(mpuface_status status) {
  if (status < MPUFACE_OK || status > MPUFACE_INTERNAL) return "unknown status";
  return mpuface::status_code_name(static_cast<StatusCode>(status));
}

void mpuface_settings_init(mpuface_settings* settings) {
  if (settings == nullptr) return;
  // The defaults are EngineSettings' own; the matcher name needs storage that outlives the call.
  static const mpuface::EngineSettings defaults;
  *settings = mpuface_settings{};
  settings->struct_size = sizeof(mpuface_settings);
  settings->matcher = defaults.matcher.c_str();
  settings->device = nullptr;
  settings->threads = defaults.threads;
  settings->create = defaults.create ? 1 : 0;
  settings->verify_threshold = defaults.verify_threshold;
  settings->max_points = defaults.max_points;
  settings->max_batch = defaults.max_batch;
  settings->batch_window_ms = defaults.batch_window_ms;
  settings->rerank = defaults.rerank;
  settings->max_preparations = defaults.max_preparations;
}

mpuface_status mpuface_open(const char* gallery_path, const mpuface_settings* settings,
                            mpuface_engine** out) {
  if (out != nullptr) *out = nullptr;
  return guarded("mpuface_open", {{gallery_path, "gallery_path"}, {out, "out"}}, [&] {
    auto wrapper = std::make_unique<mpuface_engine>();
    const mpuface::EngineSettings s = engine_settings(settings);
    wrapper->max_points = s.max_points;
    const mpuface_status status = finish(mpuface::Engine::open(gallery_path, s, wrapper->engine));
    if (status == MPUFACE_OK) *out = wrapper.release();
    return status;
  });
}

void mpuface_close(mpuface_engine* engine) {
  delete engine;
}

mpuface_status mpuface_enroll_file(mpuface_engine* engine, const char* subject, const char* path,
                                   int64_t* template_id) {
  const std::initializer_list<Arg> args = {
      {engine, "engine"}, {subject, "subject"}, {path, "path"}, {template_id, "template_id"}};
  return scan_call("mpuface_enroll_file", args, [&] {
    mpuface::Scan scan;
    const mpuface_status status = finish(mpuface::read_scan_file(path, scan));
    return status != MPUFACE_OK ? status : enroll_scan(engine, subject, scan, path, template_id);
  });
}

mpuface_status mpuface_enroll_bytes(mpuface_engine* engine, const char* subject, const void* bytes,
                                    size_t size, const char* format, int64_t* template_id) {
  const std::initializer_list<Arg> args = {
      {engine, "engine"}, {subject, "subject"}, {bytes, "bytes"}, {template_id, "template_id"}};
  return scan_call("mpuface_enroll_bytes", args, [&] {
    mpuface::Scan scan;
    const mpuface_status status = scan_from_bytes(bytes, size, format, scan);
    return status != MPUFACE_OK ? status
                                : enroll_scan(engine, subject, scan, "<bytes>", template_id);
  });
}

mpuface_status mpuface_enroll_points(mpuface_engine* engine, const char* subject, const float* xyz,
                                     const float* normals, size_t n, int64_t* template_id) {
  const std::initializer_list<Arg> args = {
      {engine, "engine"}, {subject, "subject"}, {xyz, "xyz"}, {template_id, "template_id"}};
  return scan_call("mpuface_enroll_points", args, [&] {
    mpuface::Scan scan;
    const mpuface_status status = scan_from_points(engine, xyz, normals, n, scan);
    return status != MPUFACE_OK ? status
                                : enroll_scan(engine, subject, scan, "<points>", template_id);
  });
}

mpuface_status mpuface_remove(mpuface_engine* engine, const char* subject, size_t* removed) {
  return guarded("mpuface_remove", {{engine, "engine"}, {subject, "subject"}}, [&] {
    std::size_t count = 0;
    const mpuface_status status = finish(engine->engine->remove(subject, &count));
    if (status == MPUFACE_OK && removed != nullptr) *removed = count;
    return status;
  });
}

mpuface_status mpuface_identify_file(mpuface_engine* engine, const char* path, size_t k,
                                     mpuface_identify_result** out) {
  if (out != nullptr) *out = nullptr;
  return scan_call(
      "mpuface_identify_file", {{engine, "engine"}, {path, "path"}, {out, "out"}}, [&] {
        mpuface::Scan scan;
        const mpuface_status status = finish(mpuface::read_scan_file(path, scan));
        return status != MPUFACE_OK ? status : identify_scan(engine, scan, k, path, out);
      });
}

mpuface_status mpuface_identify_bytes(mpuface_engine* engine, const void* bytes, size_t size,
                                      const char* format, size_t k, mpuface_identify_result** out) {
  if (out != nullptr) *out = nullptr;
  const std::initializer_list<Arg> args = {{engine, "engine"}, {bytes, "bytes"}, {out, "out"}};
  return scan_call("mpuface_identify_bytes", args, [&] {
    mpuface::Scan scan;
    const mpuface_status status = scan_from_bytes(bytes, size, format, scan);
    return status != MPUFACE_OK ? status : identify_scan(engine, scan, k, "<bytes>", out);
  });
}

mpuface_status mpuface_identify_points(mpuface_engine* engine, const float* xyz,
                                       const float* normals, size_t n, size_t k,
                                       mpuface_identify_result** out) {
  if (out != nullptr) *out = nullptr;
  const std::initializer_list<Arg> args = {{engine, "engine"}, {xyz, "xyz"}, {out, "out"}};
  return scan_call("mpuface_identify_points", args, [&] {
    mpuface::Scan scan;
    const mpuface_status status = scan_from_points(engine, xyz, normals, n, scan);
    return status != MPUFACE_OK ? status : identify_scan(engine, scan, k, "<points>", out);
  });
}

mpuface_status mpuface_verify_file(mpuface_engine* engine, const char* subject, const char* path,
                                   mpuface_verify_result* out) {
  const std::initializer_list<Arg> args = {
      {engine, "engine"}, {subject, "subject"}, {path, "path"}, {out, "out"}};
  return scan_call("mpuface_verify_file", args, [&] {
    mpuface::Scan scan;
    const mpuface_status status = finish(mpuface::read_scan_file(path, scan));
    return status != MPUFACE_OK ? status : verify_scan(engine, subject, scan, path, out);
  });
}

mpuface_status mpuface_verify_bytes(mpuface_engine* engine, const char* subject, const void* bytes,
                                    size_t size, const char* format, mpuface_verify_result* out) {
  const std::initializer_list<Arg> args = {
      {engine, "engine"}, {subject, "subject"}, {bytes, "bytes"}, {out, "out"}};
  return scan_call("mpuface_verify_bytes", args, [&] {
    mpuface::Scan scan;
    const mpuface_status status = scan_from_bytes(bytes, size, format, scan);
    return status != MPUFACE_OK ? status : verify_scan(engine, subject, scan, "<bytes>", out);
  });
}

mpuface_status mpuface_stats_get(const mpuface_engine* engine, mpuface_stats* out) {
  return guarded("mpuface_stats_get", {{engine, "engine"}, {out, "out"}}, [&] {
    const mpuface::EngineStats s = engine->engine->stats();
    *out = mpuface_stats{s.subjects, s.templates, s.enrolls,        s.removes, s.identifies,
                         s.verifies, s.batches,   s.batched_probes, s.failures};
    return MPUFACE_OK;
  });
}

mpuface_status mpuface_check(const mpuface_engine* engine) {
  return guarded("mpuface_check", {{engine, "engine"}},
                 [&] { return finish(engine->engine->check()); });
}

}  // extern "C"
