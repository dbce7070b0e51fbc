#include "enroll/enroll.hpp"

#include <chrono>
#include <cstdio>

#include "landmarks/frame_refine.hpp"
#include "mpuface/error.hpp"

namespace mpuface {

namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

std::string fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", digits, v);
  return buf;
}

void check_face_sized(const Scan& scan, const std::string& name, const EnrollSettings& s) {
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

Scan clean_scan(const Scan& scan, const std::string& source_name, const EnrollSettings& settings) {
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

EnrollResult build_template(const Scan& scan, const std::string& source_name,
                            std::uint64_t source_hash, const EnrollSettings& settings) {
  EnrollResult result;
  const auto t0 = Clock::now();
  Scan clean = clean_scan(scan, source_name, settings);
  result.removed_points = scan.points.size() - clean.points.size();
  result.timings.preprocess_ms = ms_since(t0);

  const auto t1 = Clock::now();
  const MpuImplicit mpu = MpuImplicit::fit(clean.points, clean.normals, settings.mpu);
  result.timings.fit_ms = ms_since(t1);
  result.mpu = mpu.stats();

  // Hu & Liu, Sect. 2.2: landmarks on the coarse levels give the canonical frame.
  const auto t2 = Clock::now();
  LandmarkResult lm = detect_landmarks(mpu, clean, settings.landmarks);
  // The same as the probes (probe.cpp): a misdetected HK frame gives way to the fallback, and a
  // fallback frame, which follows another convention than HK frames, is brought over to theirs.
  check_and_refine_frame(lm, clean, settings);
  if (!lm.ok() || (lm.method == LandmarkMethod::kFallback && !settings.allow_fallback)) {
    throw_no_face(source_name,
                  "no landmarks: " + (lm.reason.empty() ? "fallback refused" : lm.reason));
  }
  result.timings.landmarks_ms = ms_since(t2);
  result.landmarks = lm.method;
  result.landmark_note = lm.reason;

  // Bake only the upper face, in the canonical frame (the fit moves with it, no refit).
  const auto t3 = Clock::now();
  Scan crop = crop_upper_face(clean, lm.to_canonical, settings.crop);
  if (crop.points.size() < settings.min_points / 4) {
    throw_parse(source_name,
                "the upper-face crop keeps only " + std::to_string(crop.points.size()) + " points");
  }
  result.tmpl.grid = bake(TransformedImplicit(mpu, lm.to_canonical), crop.points, settings.bake);
  result.timings.bake_ms = ms_since(t3);
  const auto put = [&](const char* name, const DetectedLandmark& d) {
    result.tmpl.meta.landmarks[name] = {(lm.to_canonical * d.position).cast<float>(),
                                        static_cast<float>(d.found ? d.confidence : 0.0)};
  };
  put("nose_tip", lm.nose_tip);
  put("right_eye_inner", lm.right_eye_inner);
  put("left_eye_inner", lm.left_eye_inner);
  result.tmpl.meta.canonical = lm.to_canonical.matrix().cast<float>();
  result.registered = std::move(crop);
  result.tmpl.meta.mpu = settings.mpu;
  result.tmpl.meta.source_hash = source_hash;
  result.tmpl.meta.source_name = source_name;
  return result;
}

}  // namespace mpuface
