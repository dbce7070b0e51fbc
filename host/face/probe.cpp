#include "face/probe.hpp"

#include <chrono>
#include <utility>

#include "face/prepare_face.hpp"

namespace mpuface {

PreparedProbe prepare_probe(const Scan& raw, const std::string& source_name,
                            const ProbeSettings& settings) {
  const auto t0 = std::chrono::steady_clock::now();
  PrepareFaceOptions options;
  options.fit = FaceFit::kCoarse;
  options.upper_face_only = settings.upper_face_only;
  options.spacing_mm = settings.spacing_mm;
  options.max_alternatives = settings.max_alternatives;
  PreparedFace face = prepare_face(raw, source_name, settings.face, options);
  PreparedProbe out;
  out.scan = std::move(face.crop);
  out.landmarks = std::move(face.landmarks);
  out.to_canonical = face.to_canonical;
  out.quality = face.quality;
  out.location = std::move(face.location);
  out.alternatives = std::move(face.alternatives);
  out.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

std::vector<const Scan*> PreparedProbe::frames() const {
  std::vector<const Scan*> out{&scan};
  for (const FrameAlternative& a : alternatives) out.push_back(&a.crop);
  return out;
}

AcquisitionQuality acquisition_quality(const ScanQuality& quality, const FaceLocation& location,
                                       const LandmarkResult& landmarks) {
  AcquisitionQuality q;
  q.landmark_method = landmark_method_name(landmarks.method);
  q.landmark_confidence = landmarks.confidence;
  q.fallback_used = landmarks.method == LandmarkMethod::kFallback ||
                    landmarks.method == LandmarkMethod::kReference;
  q.face_located = location.found;
  q.location_confidence = location.found ? location.confidence : 0.0;
  q.spacing_mm = quality.spacing_mm;
  q.depth_step_mm = quality.depth_step_mm;
  q.noise_mm = quality.noise_mm;
  q.points = quality.points;
  q.weak = weak_acquisition(q);
  return q;
}

}  // namespace mpuface
