#include "face/prepare_face.hpp"

#include <chrono>
#include <utility>

#include "core/clock.hpp"
#include "core/format.hpp"
#include "face/frame_refine.hpp"
#include "geometry/preprocess.hpp"
#include "mpuface/error.hpp"

namespace mpuface {

namespace {

using Clock = std::chrono::steady_clock;

void check_face_sized(const Scan& scan, const std::string& name, const FaceSettings& s) {
  if (scan.points.size() < s.min_points) {
    throw_parse(name, "too few points for a face scan (" + std::to_string(scan.points.size()) +
                          ", need at least " + std::to_string(s.min_points) + ")");
  }
  Eigen::Vector3f lo = scan.points.front(), hi = lo;
  for (const Eigen::Vector3f& p : scan.points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const float extent = (hi - lo).maxCoeff();
  if (extent < s.min_extent_mm || extent > s.max_extent_mm) {
    throw_parse(name, "not a face-sized object: its largest extent is " + fixed(extent, 3) +
                          " mm, expected " + fixed(s.min_extent_mm, 0) + "-" +
                          fixed(s.max_extent_mm, 0) + " mm (is it in millimetres?)");
  }
}

}  // namespace

Scan clean_scan(const Scan& scan, const std::string& source_name, const FaceSettings& settings) {
  validate_scan(scan, source_name);
  check_face_sized(scan, source_name, settings);
  Scan clean = scan;
  const std::size_t before = clean.points.size();
  if (!clean.has_normals()) estimate_normals(clean, settings.normals);
  if (settings.remove_spikes) remove_spikes(clean, settings.spikes);
  if (settings.remove_outliers) remove_statistical_outliers(clean, settings.outliers);
  if (clean.points.size() < settings.min_points) {
    throw_parse(source_name, "too few points left after cleaning (" +
                                 std::to_string(clean.points.size()) + " of " +
                                 std::to_string(before) + ")");
  }
  return clean;
}

PreparedFace prepare_face(const Scan& raw, const std::string& source_name,
                          const FaceSettings& settings, const PrepareFaceOptions& options) {
  PreparedFace out;
  auto t = Clock::now();
  out.clean = clean_scan(raw, source_name, settings);
  out.removed_points = raw.points.size() - out.clean.points.size();
  out.clean_ms = ms_since(t);

  // Hu & Liu, Sect. 2.2: landmarks on the coarse levels give the canonical frame. Enrollment fits
  // every level (it bakes the fit) and reads the coarse ones; probes fit only the coarse ones.
  t = Clock::now();
  if (options.fit == FaceFit::kFull) {
    out.mpu = std::make_unique<MpuImplicit>(
        MpuImplicit::fit(out.clean.points, out.clean.normals, settings.mpu));
    out.fit_ms = ms_since(t);
    t = Clock::now();
    out.landmarks = detect_landmarks(*out.mpu, out.clean, settings.landmarks);
  } else {
    out.landmarks = locate_landmarks(out.clean, settings.mpu, settings.landmarks);
  }
  // A misdetected HK frame gives way to the fallback, and a fallback frame, which follows another
  // convention than HK frames, is brought over to theirs (Salah, Alyuz & Akarun 2008).
  check_and_refine_frame(out.landmarks, out.clean, settings);
  if (!out.landmarks.ok()) {
    throw_no_face(source_name, "no landmarks found: " + out.landmarks.reason);
  }
  if (out.landmarks.method == LandmarkMethod::kFallback && !settings.allow_fallback) {
    throw_no_face(source_name, "only the symmetry fallback found a frame (" + out.landmarks.reason +
                                   ") and the fallback is off");
  }
  out.to_canonical = out.landmarks.to_canonical;
  out.landmarks_ms = ms_since(t);

  t = Clock::now();
  out.crop = options.upper_face_only ? crop_upper_face(out.clean, out.to_canonical, settings.crop)
                                     : transform_scan(out.clean, out.to_canonical);
  if (options.spacing_mm > 0 && !out.crop.empty()) {
    out.crop = resample_uniform(out.crop, options.spacing_mm);
  }
  if (out.crop.points.size() < settings.min_crop_points) {
    throw_parse(source_name,
                std::string(options.upper_face_only ? "the upper-face crop" : "the face") +
                    " keeps " + std::to_string(out.crop.points.size()) + " points (fewer than " +
                    std::to_string(settings.min_crop_points) + ")");
  }
  out.crop_ms = ms_since(t);
  return out;
}

}  // namespace mpuface
