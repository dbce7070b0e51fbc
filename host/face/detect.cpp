// The landmark detector's main flow (spec Sect. 3): sample L1 and L2, nose-tip candidates from
// L1 peaks, eye-corner pits on L2, the best triple under the geometric checks, the nose tip
// re-taken along the face's own z, the filled-hole check, then the frame.
#include <algorithm>
#include <chrono>
#include <cmath>

#include "face/detect_parts.hpp"
#include "face/landmarks.hpp"
#include "geometry/preprocess.hpp"
#include "mpuface/error.hpp"

namespace mpuface {

using namespace landmarks_detail;

const char* landmark_method_name(LandmarkMethod m) {
  switch (m) {
    case LandmarkMethod::kNone:
      return "none";
    case LandmarkMethod::kHk:
      return "hk";
    case LandmarkMethod::kFallback:
      return "fallback";
    case LandmarkMethod::kReference:
      return "reference";
  }
  return "unknown";
}

namespace {

using Clock = std::chrono::steady_clock;

// supported[i]: sample i has an input point within `distance` (else it rests on a filled hole).
std::vector<char> support(const std::vector<SurfaceSample>& samples, const KdTree& data,
                          float distance) {
  std::vector<char> out(samples.size(), 0);
  const float d2 = distance * distance;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    float sq = 0;
    out[i] = samples[i].ok && data.nearest(samples[i].position, &sq) >= 0 && sq <= d2;
  }
  return out;
}

bool supported(const KdTree& data, const Eigen::Vector3d& p, float distance) {
  float sq = 0;
  return data.nearest(p.cast<float>(), &sq) >= 0 && sq <= distance * distance;
}

// The HK path; returns false with `why` set when no triple passes.
bool detect_hk(const std::vector<SurfaceSample>& coarse, const std::vector<SurfaceSample>& fine,
               const std::vector<char>& fine_supported, const std::vector<SurfaceSample>& eyes,
               const std::vector<char>& eyes_supported, const Eigen::Vector3d& forward,
               const KdTree& data, const LandmarkSettings& s, LandmarkResult& r, std::string& why) {
  const std::vector<NoseCandidate> noses = nose_candidates(coarse, fine, forward, s);
  if (noses.empty()) {
    why = "no convex elliptical (peak) region on L1 large enough for a nose tip";
    return false;
  }
  Triple best;
  double best_score = -1;
  const double top = noses.front().score;
  for (const NoseCandidate& nose : noses) {
    const Triple t =
        best_triple(nose, eye_pits(eyes, eyes_supported, nose.position, s), forward, s);
    if (t.score < 0) continue;
    // A less protruding peak must have a clearly better eye pair to win.
    const double score = t.score * nose_prior(nose, top);
    if (score > best_score) {
      best_score = score;
      best = t;
    }
  }
  if (best.score < 0) {
    why = "no pair of concave elliptical (pit) points passes the eye-corner checks for any of " +
          std::to_string(noses.size()) + " nose-tip candidates";
    return false;
  }
  // With the eyes fixed, the tip is re-taken as the most protruding point along the face's own
  // z (not the sensor's) on the midline below the eyes; the frame moves with it, so iterate.
  // First the nose candidate that fits these eyes best (height above the tip, protrusion).
  Eigen::Vector3d nose = best.nose;
  double fit = -1;
  for (const NoseCandidate& c : noses) {
    try {
      const Eigen::Isometry3d t = canonical_transform({c.position, best.right, best.left}, s.frame);
      const double height = 0.5 * (t * best.right + t * best.left).y();
      const double f = std::exp(-0.5 * std::pow((height - s.eye_height_typical_mm) / 8.0, 2)) *
                       nose_prior(c, top);
      if (f > fit) {
        fit = f;
        nose = c.position;
      }
    } catch (const Error&) {
    }
  }
  const Eigen::Vector3d start = nose;
  for (int it = 0; it < 3; ++it) {
    const Eigen::Isometry3d t = canonical_transform({nose, best.right, best.left}, s.frame);
    const Eigen::Vector3d eyes = t * (0.5 * (best.right + best.left));
    double top = -1e300;
    for (std::size_t i = 0; i < fine.size(); ++i) {
      if (!fine_supported[i]) continue;
      if ((fine[i].position.cast<double>() - start).norm() > s.nose_refine_mm) continue;
      const Eigen::Vector3d c = t * fine[i].position.cast<double>();
      const double below = eyes.y() - c.y();
      if (std::abs(c.x()) > s.nose_midline_mm || below < s.eye_height_min_mm ||
          below > s.eye_height_max_mm) {
        continue;
      }
      if (c.z() > top) {
        top = c.z();
        nose = fine[i].position.cast<double>();
      }
    }
  }
  if (!supported(data, nose, s.hole_distance_mm)) {
    why = "the nose tip rests on a filled hole (no scan point within " +
          std::to_string(s.hole_distance_mm) + " mm)";
    return false;
  }
  r.method = LandmarkMethod::kHk;
  r.nose_tip = {nose, std::min(1.0, best_score / std::max(best.score, 1e-9)), true};
  r.right_eye_inner = {best.right, best.confidence, true};
  r.left_eye_inner = {best.left, best.confidence, true};
  r.confidence = std::min(r.nose_tip.confidence, best.confidence);
  r.to_canonical = canonical_transform(r.triangle(), s.frame);
  return true;
}

}  // namespace

LandmarkResult detect_landmarks(const MpuImplicit& mpu, const Scan& clean,
                                const LandmarkSettings& s) {
  const auto t0 = Clock::now();
  LandmarkResult r;
  if (s.coarse_level < 0 || s.fine_level < s.coarse_level) {
    throw Error(ErrorKind::kUsage, "landmark levels must satisfy 0 <= coarse (" +
                                       std::to_string(s.coarse_level) + ") <= fine (" +
                                       std::to_string(s.fine_level) + ")");
  }
  if (clean.points.size() < 3 || !clean.has_normals()) {
    r.reason = "too few points with normals for landmarks";
    return r;
  }
  const Scan seeds = resample_uniform(clean, s.sample_spacing_mm);
  r.coarse_samples =
      sample_surface(MpuLevel(mpu, s.coarse_level), seeds.points, s.coarse_hk, s.projection);
  r.fine_samples =
      sample_surface(MpuLevel(mpu, s.fine_level), seeds.points, s.fine_hk, s.projection);
  const KdTree data(clean.points);
  const int eye_level = s.eye_level < 0 ? s.fine_level : s.eye_level;
  std::vector<SurfaceSample> eye_samples;
  if (eye_level != s.fine_level) {
    eye_samples = sample_surface(MpuLevel(mpu, eye_level), seeds.points, s.fine_hk, s.projection);
  }
  const std::vector<SurfaceSample>& eyes = eye_level != s.fine_level ? eye_samples : r.fine_samples;
  const std::vector<char> fine_supported = support(r.fine_samples, data, s.hole_distance_mm);
  const std::vector<char> eyes_supported =
      eye_level != s.fine_level ? support(eyes, data, s.hole_distance_mm) : fine_supported;
  const Eigen::Vector3d forward = forward_axis(clean);

  std::string why;
  if (!detect_hk(r.coarse_samples, r.fine_samples, fine_supported, eyes, eyes_supported, forward,
                 data, s, r, why)) {
    LandmarkResult reset;
    reset.coarse_samples = std::move(r.coarse_samples);
    reset.fine_samples = std::move(r.fine_samples);
    r = std::move(reset);
    std::string fallback_why;
    if (!s.fallback || !symmetry_fallback(r.fine_samples, forward, s, r, fallback_why)) {
      r.method = LandmarkMethod::kNone;
      r.reason = why + (s.fallback ? "; no symmetry fallback either: " + fallback_why : "");
    } else {
      r.reason = why + "; used the symmetry fallback";
    }
  } else if (s.dense_tip) {
    r.nose_tip.position =
        refine_tip_dense(MpuLevel(mpu, s.fine_level), clean, data, r.triangle(), s);
    r.to_canonical = canonical_transform(r.triangle(), s.frame);
  }
  if (r.method == LandmarkMethod::kHk && s.symmetry_frame) {
    r.to_canonical = refine_frame_by_symmetry(r.fine_samples, fine_supported, r.to_canonical);
  }
  r.ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  return r;
}

LandmarkResult locate_landmarks(const Scan& clean, const MpuSettings& mpu,
                                const LandmarkSettings& s) {
  const auto t0 = Clock::now();
  MpuSettings coarse = mpu;
  coarse.max_level = std::max(s.fine_level, s.eye_level);  // only the coarse levels are needed
  const MpuImplicit fit = MpuImplicit::fit(clean.points, clean.normals, coarse);
  LandmarkResult r = detect_landmarks(fit, clean, s);
  r.ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  return r;
}

}  // namespace mpuface
