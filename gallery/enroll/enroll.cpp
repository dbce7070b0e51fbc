#include "enroll/enroll.hpp"

#include <chrono>
#include <utility>

#include "core/clock.hpp"
#include "face/probe.hpp"

namespace mpuface {

EnrollResult build_template(const Scan& scan, const std::string& source_name,
                            std::uint64_t source_hash, const EnrollSettings& settings) {
  PrepareFaceOptions options;
  options.fit = FaceFit::kFull;
  PreparedFace face = prepare_face(scan, source_name, settings, options);
  EnrollResult result;
  result.removed_points = face.removed_points;
  result.timings.preprocess_ms = face.clean_ms;
  result.timings.fit_ms = face.fit_ms;
  result.timings.landmarks_ms = face.landmarks_ms;
  result.mpu = face.mpu->stats();
  const LandmarkResult& lm = face.landmarks;
  result.landmarks = lm.method;
  result.landmark_note = lm.reason;
  result.quality = acquisition_quality(face.quality, face.location, lm);

  // Bake only the upper face, in the canonical frame (the fit moves with it, no refit).
  const auto t = std::chrono::steady_clock::now();
  result.tmpl.grid =
      bake(TransformedImplicit(*face.mpu, lm.to_canonical), face.crop.points, settings.bake);
  result.timings.bake_ms = face.crop_ms + ms_since(t);
  const auto put = [&](const char* name, const DetectedLandmark& d) {
    result.tmpl.meta.landmarks[name] = {(lm.to_canonical * d.position).cast<float>(),
                                        static_cast<float>(d.found ? d.confidence : 0.0)};
  };
  put("nose_tip", lm.nose_tip);
  put("right_eye_inner", lm.right_eye_inner);
  put("left_eye_inner", lm.left_eye_inner);
  result.tmpl.meta.canonical = lm.to_canonical.matrix().cast<float>();
  result.registered = std::move(face.crop);
  result.tmpl.meta.mpu = settings.mpu;
  result.tmpl.meta.source_hash = source_hash;
  result.tmpl.meta.source_name = source_name;
  return result;
}

}  // namespace mpuface
