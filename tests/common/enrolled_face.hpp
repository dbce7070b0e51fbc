// A built-in face enrolled once a test process: enrolled_face(seed, subject, category) captures
// the built-in model's subject in that category with the gavabdb preset (synth::capture_scan)
// and enrolls it (build_template, source "cara<subject>_<category>.ply", hash = subject). The
// tests that only need some enrolled face share one instead of each building its own.
#pragma once

#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <tuple>

#include "enroll/enroll.hpp"
#include "synth/capture.hpp"
#include "synth/face_model.hpp"

namespace mpuface::testing {

inline const EnrollResult& enrolled_face(int seed, int subject, const std::string& category) {
  static std::mutex mutex;
  static std::map<std::tuple<int, int, std::string>, std::unique_ptr<EnrollResult>> faces;
  const std::lock_guard<std::mutex> lock(mutex);
  std::unique_ptr<EnrollResult>& face = faces[{seed, subject, category}];
  if (!face) {
    static const synth::FaceModel model = synth::subdivide(synth::builtin_face_model());
    const Scan scan =
        synth::capture_scan(model, synth::make_preset("gavabdb"), seed, subject, category).scan;
    face = std::make_unique<EnrollResult>(
        build_template(scan, "cara" + std::to_string(subject) + "_" + category + ".ply",
                       static_cast<std::uint64_t>(subject)));
  }
  return *face;
}

}  // namespace mpuface::testing
