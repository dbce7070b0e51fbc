#include "match/probe.hpp"

#include <chrono>

#include "geometry/preprocess.hpp"
#include "landmarks/frame_refine.hpp"
#include "mpuface/error.hpp"

namespace mpuface {

PreparedProbe prepare_probe(const Scan& raw, const std::string& source_name,
                            const ProbeSettings& settings) {
  const auto t0 = std::chrono::steady_clock::now();
  PreparedProbe out;
  const Scan clean = clean_scan(raw, source_name, settings.clean);
  out.landmarks = locate_landmarks(clean, settings.clean.mpu, settings.clean.landmarks);
  // The same as enrollment (enroll.cpp): a misdetected HK frame gives way to the fallback, and a
  // fallback frame, which follows another convention than HK frames, is brought over to theirs.
  check_and_refine_frame(out.landmarks, clean, settings.clean);
  if (!out.landmarks.ok()) {
    throw_no_face(source_name, "no landmarks found: " + out.landmarks.reason);
  }
  if (out.landmarks.method == LandmarkMethod::kFallback && !settings.allow_fallback) {
    throw_no_face(source_name, "only the symmetry fallback found a frame (" + out.landmarks.reason +
                                   ") and the fallback is off");
  }
  out.to_canonical = out.landmarks.to_canonical;
  Scan crop = settings.upper_face_only ? crop_upper_face(clean, out.to_canonical, settings.crop)
                                       : transform_scan(clean, out.to_canonical);
  if (settings.spacing_mm > 0 && !crop.empty()) crop = resample_uniform(crop, settings.spacing_mm);
  constexpr std::size_t kMinPoints = 100;
  if (crop.points.size() < kMinPoints) {
    throw_parse(source_name,
                std::string(settings.upper_face_only ? "the upper-face crop" : "the face") +
                    " keeps " + std::to_string(crop.points.size()) + " points (fewer than " +
                    std::to_string(kMinPoints) + ")");
  }
  out.scan = std::move(crop);
  out.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace mpuface
