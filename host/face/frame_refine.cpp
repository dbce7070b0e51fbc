// Refining symmetry-fallback frames by rigid ICP against an average face (Salah, Alyuz & Akarun,
// J. Electronic Imaging 2008: registration to an average face model). See frame_refine.hpp.
#include "face/frame_refine.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <string_view>
#include <utility>

#include "core/format.hpp"
#include "face/detect_parts.hpp"
#include "face/locate_face.hpp"
#include "face/reference_face.hpp"
#include "geometry/kdtree.hpp"
#include "geometry/preprocess.hpp"
#include "mpuface/error.hpp"
#include "mpuface/scan_io.hpp"
#include "registration/kdtree_correspondence.hpp"

namespace mpuface {

// The table of face/assets/ files that the build embeds (cmake/embed_kernels.cmake).
namespace face_embedded {
extern const std::pair<std::string_view, std::string_view> kFiles[];
extern const int kFileCount;
}  // namespace face_embedded

namespace {

// The reference (reference_face.hpp) as the build embedded it:
// face/assets/reference_upper_face.ply.
Scan load_reference() {
  for (int i = 0; i < face_embedded::kFileCount; ++i) {
    if (face_embedded::kFiles[i].first == kReferenceFaceAsset) {
      return parse_scan(face_embedded::kFiles[i].second, ScanFormat::kPly, kReferenceFaceAsset);
    }
  }
  throw Error(ErrorKind::kInternal, std::string("the build embedded no ") + kReferenceFaceAsset);
}

struct Reference {
  Scan scan;
  KdTree tree;  // over scan.points (declared after it: built from it, holds a reference)
  Reference() : scan(load_reference()), tree(scan.points) {}
};

const Reference& reference() {
  static const Reference r;  // C++11 magic statics: built once, thread-safe
  return r;
}

// The HK frame's origin is the subject's own nose tip, the most protruding point along the
// face's z (detect.cpp); the ICP's origin is where the mean face's tip lands, which a longer or
// shorter nose than the mean's moves by several mm. So the rotation is the ICP's, the origin the
// scan point within `radius` of the ICP's origin that protrudes most along the refined z.
Eigen::Isometry3d anchor_at_nose_tip(const Scan& clean, const Eigen::Isometry3d& frame,
                                     float radius) {
  double top = -1e300;
  Eigen::Vector3d tip = frame.inverse().translation();
  const Eigen::Vector3d centre = tip;
  for (const Eigen::Vector3f& p : clean.points) {
    const Eigen::Vector3d q = p.cast<double>();
    if ((q - centre).squaredNorm() > double(radius) * radius) continue;
    const double z = (frame.linear() * q).z();
    if (z > top) {
      top = z;
      tip = q;
    }
  }
  Eigen::Isometry3d out = frame;
  out.translation() = -(frame.linear() * tip);
  return out;
}

}  // namespace

const Scan& reference_upper_face() {
  return reference().scan;
}

FrameRefinement refine_frame_to_reference(const Scan& clean, const Eigen::Isometry3d& to_canonical,
                                          const FrameRefineSettings& s) {
  FrameRefinement out;
  out.to_canonical = to_canonical;
  if (!clean.has_normals()) {
    out.note = "frame refinement skipped: the scan has no normals";
    return out;
  }
  const Reference& ref = reference();
  const KdTreeCorrespondence step{&ref.tree, &ref.scan, true, false};
  Eigen::Isometry3d frame = to_canonical;
  MatchResult r;
  constexpr std::size_t kMinPoints = 100;
  for (int pass = 0; pass < std::max(1, s.passes); ++pass) {
    // Cropped in the current frame each pass: the first crop, in the fallback frame, is cut
    // along planes that are still tilted against the reference's.
    Scan crop = crop_upper_face(clean, frame, s.crop);
    if (s.spacing_mm > 0 && !crop.empty()) crop = resample_uniform(crop, s.spacing_mm);
    if (crop.points.size() < kMinPoints) {
      out.note = "frame refinement rejected: the upper-face crop keeps " +
                 std::to_string(crop.points.size()) + " points";
      return out;
    }
    r = run_icp(crop.points, crop.normals, step, Eigen::Isometry3d::Identity(), s.icp);
    frame = r.pose * frame;
  }
  if (s.anchor_radius_mm > 0) frame = anchor_at_nose_tip(clean, frame, s.anchor_radius_mm);
  const Eigen::Isometry3d correction = frame * to_canonical.inverse();
  out.inlier_fraction = r.inlier_fraction;
  out.rms_mm = std::sqrt(r.mse_mm2);
  out.rotation_deg = rotation_angle_deg(correction.linear());
  out.translation_mm = correction.translation().norm();
  const std::string what = fixed(out.rotation_deg, 1) + " deg, " + fixed(out.translation_mm, 1) +
                           " mm; inliers " + fixed(out.inlier_fraction, 2) + ", RMS " +
                           fixed(out.rms_mm, 2) + " mm";
  if (out.inlier_fraction < s.min_inlier_fraction) {
    out.note = "frame refinement rejected: too few inliers (" + what + ", need " +
               fixed(s.min_inlier_fraction, 2) + ")";
  } else if ((out.rotation_deg > s.max_rotation_deg || out.translation_mm > s.max_translation_mm) &&
             out.inlier_fraction < s.trust_inlier_fraction) {
    out.note = "frame refinement rejected: correction too large (" + what + ", limits " +
               fixed(s.max_rotation_deg, 0) + " deg, " + fixed(s.max_translation_mm, 0) + " mm)";
  } else {
    out.accepted = true;
    out.to_canonical = frame;
    out.note = "frame refined against the mean face (" + what + ")";
  }
  return out;
}

bool refine_fallback_landmarks(LandmarkResult& lm, const Scan& clean,
                               const FrameRefineSettings& s) {
  if (lm.method != LandmarkMethod::kFallback) return false;
  const FrameRefinement f = refine_frame_to_reference(clean, lm.to_canonical, s);
  lm.reason += (lm.reason.empty() ? "" : "; ") + f.note;
  if (!f.accepted) return false;
  // The fallback's eye corners are placeholders at fixed canonical coordinates: keep those
  // coordinates in the new frame. The nose tip is the new origin (with the anchoring, the scan
  // point re-taken as the tip), as in the HK frame.
  const Eigen::Isometry3d back = f.to_canonical.inverse();
  const Eigen::Isometry3d move = back * lm.to_canonical;
  lm.right_eye_inner.position = move * lm.right_eye_inner.position;
  lm.left_eye_inner.position = move * lm.left_eye_inner.position;
  lm.nose_tip.position = back.translation();
  lm.to_canonical = f.to_canonical;
  return true;
}

namespace {

// The refinement's tolerance follows the scan's noise (FaceSettings::frame_tolerance_mm).
FrameRefineSettings for_scan(FrameRefineSettings s, const FaceSettings& settings) {
  s.icp.tolerance_end_mm = std::max(s.icp.tolerance_end_mm, settings.frame_tolerance_mm);
  s.icp.tolerance_start_mm = std::max(s.icp.tolerance_start_mm, 4.0 * s.icp.tolerance_end_mm);
  return s;
}

}  // namespace

namespace {

// A frame offered for a scan, what the refinement against the mean face made of it, and how well
// the mean face fits the scan from it (fit_mean_face: the same reference points for every offer,
// so that offers compare; the refinement's inlier share is over each frame's own crop).
struct Offer {
  LandmarkResult lm;
  FrameRefinement f;
  MeanFaceFit fit;
};

bool better_fit(const MeanFaceFit& a, const MeanFaceFit& b) {
  if (a.inlier_fraction != b.inlier_fraction) return a.inlier_fraction > b.inlier_fraction;
  return a.rms_mm < b.rms_mm;
}

// Takes the refined frame where the refinement was accepted; the eye corners keep their
// canonical coordinates, the nose tip is the new origin (as refine_fallback_landmarks).
void apply_refinement(Offer& o) {
  if (!o.f.accepted) return;
  const Eigen::Isometry3d back = o.f.to_canonical.inverse();
  const Eigen::Isometry3d move = back * o.lm.to_canonical;
  o.lm.right_eye_inner.position = move * o.lm.right_eye_inner.position;
  o.lm.left_eye_inner.position = move * o.lm.left_eye_inner.position;
  o.lm.nose_tip.position = back.translation();
  o.lm.to_canonical = o.f.to_canonical;
}

std::string fit_text(const MeanFaceFit& f) {
  return fixed(f.inlier_fraction, 2) + " of the mean face, RMS " + fixed(f.rms_mm, 2) + " mm";
}

}  // namespace

Eigen::Isometry3d refine_located_frame(const Scan& clean, const Eigen::Isometry3d& to_canonical,
                                       const FaceSettings& settings,
                                       const FrameRefineSettings& given) {
  const FrameRefinement f =
      refine_frame_to_reference(clean, to_canonical, for_scan(given, settings));
  return f.accepted ? f.to_canonical : to_canonical;
}

std::optional<Eigen::Isometry3d> confirm_or_replace_frame(
    LandmarkResult& lm, const FaceLocation& location, const ScanQuality& quality, const Scan& clean,
    const FaceSettings& settings, const FrameRefineSettings& given) {
  const FrameRefineSettings s = for_scan(given, settings);
  std::string why = lm.reason.empty() ? "no landmarks" : lm.reason;
  MeanFaceFit hk_fit;
  const bool hk = lm.method == LandmarkMethod::kHk;
  if (hk) {
    if (!settings.check_hk_frame) return std::nullopt;
    const FrameRefinement f = refine_frame_to_reference(clean, lm.to_canonical, s);
    if (f.rotation_deg <= s.hk_max_rotation_deg) return std::nullopt;
    why = "HK frame " + fixed(f.rotation_deg, 0) + " deg from the mean face (limit " +
          fixed(s.hk_max_rotation_deg, 0) + " deg)";
    hk_fit = fit_mean_face(clean, quality, lm.to_canonical, settings.locate);
  }
  // The located frame (the mean face's tip is the origin; its inner eye corners are placeholders
  // at the fallback's fixed canonical coordinates, fallback.cpp) and, where it finds one, the
  // symmetry fallback's: the one the mean face fits better is offered against the HK frame.
  Offer best;
  best.lm.method = LandmarkMethod::kReference;
  best.lm.to_canonical = location.to_canonical;
  const Eigen::Isometry3d back = location.to_canonical.inverse();
  best.lm.nose_tip = {back.translation(), location.confidence, true};
  landmarks_detail::place_eye_placeholders(best.lm);
  best.lm.confidence = location.confidence;
  best.f = refine_frame_to_reference(clean, location.to_canonical, s);
  apply_refinement(best);
  best.fit = fit_mean_face(clean, quality, best.lm.to_canonical, settings.locate);
  best.lm.reason = location.reason + "; " + best.f.note + "; fits " + fit_text(best.fit);
  std::string fallback_why;
  Offer fb;
  if (settings.landmarks.fallback &&
      landmarks_detail::symmetry_fallback(lm.fine_samples, landmarks_detail::forward_axis(clean),
                                          settings.landmarks, fb.lm, fallback_why)) {
    fb.f = refine_frame_to_reference(clean, fb.lm.to_canonical, s);
    apply_refinement(fb);
    fb.fit = fit_mean_face(clean, quality, fb.lm.to_canonical, settings.locate);
    fb.lm.reason = "used the symmetry fallback: " + fb.f.note + "; fits " + fit_text(fb.fit) +
                   " (the located frame " + fit_text(best.fit) + ")";
    if (better_fit(fb.fit, best.fit)) best = std::move(fb);
  }
  // An HK frame the mean face fits about as well as the best offer stays: its landmarks are the
  // subject's own, the offers' the mean face's.
  // So does one whose best other frame the mean face's refinement could not confirm (too few
  // inliers). Both guard faces unlike the mean face (hk_keep_margin in frame_refine.hpp).
  if (hk &&
      (hk_fit.inlier_fraction >= best.fit.inlier_fraction - s.hk_keep_margin || !best.f.accepted)) {
    lm.reason += (lm.reason.empty() ? "" : "; ") + why + ", kept: it fits " + fit_text(hk_fit) +
                 " (the best other frame " + fit_text(best.fit) + ")";
    return best.lm.to_canonical;
  }
  std::optional<Eigen::Isometry3d> rival;
  if (hk) rival = lm.to_canonical;
  best.lm.reason =
      (hk ? why + ", rejected (fits " + fit_text(hk_fit) + ")" : why) + "; " + best.lm.reason;
  best.lm.coarse_samples = std::move(lm.coarse_samples);
  best.lm.fine_samples = std::move(lm.fine_samples);
  best.lm.ms = lm.ms;
  lm = std::move(best.lm);
  return rival;
}

void check_and_refine_frame(LandmarkResult& lm, const Scan& clean, const FaceSettings& settings,
                            const FrameRefineSettings& given) {
  const FrameRefineSettings s = for_scan(given, settings);
  if (lm.method == LandmarkMethod::kHk && settings.check_hk_frame) {
    // Only the rotation decides: the inlier share also dropped on correct sfm3448 frames (faces
    // less like the built-in mean), the rotation of a correct frame never came near the limit.
    const FrameRefinement f = refine_frame_to_reference(clean, lm.to_canonical, s);
    if (f.rotation_deg > s.hk_max_rotation_deg) {
      const std::string rejected = "HK frame rejected: " + fixed(f.rotation_deg, 0) +
                                   " deg from the mean face (limit " +
                                   fixed(s.hk_max_rotation_deg, 0) + " deg)";
      LandmarkResult fb;
      std::string why = "the fallback is off";
      if (settings.landmarks.fallback && landmarks_detail::symmetry_fallback(
                                             lm.fine_samples, landmarks_detail::forward_axis(clean),
                                             settings.landmarks, fb, why)) {
        fb.reason = rejected + "; used the symmetry fallback";
        fb.coarse_samples = std::move(lm.coarse_samples);
        fb.fine_samples = std::move(lm.fine_samples);
        fb.ms = lm.ms;
        lm = std::move(fb);
      } else {
        lm.reason += (lm.reason.empty() ? "" : "; ") + rejected + ", but kept: no symmetry " +
                     "fallback (" + why + ")";
      }
    }
  }
  if (settings.refine_fallback_frame) refine_fallback_landmarks(lm, clean, s);
}

}  // namespace mpuface
