// confirm_or_replace_frame and the trusted large correction of refine_frame_to_reference
// (host/face/frame_refine.cpp) on a located depth-camera capture: a correct HK frame is kept bit
// for bit, an HK frame turned 40 deg off is replaced by a frame near the truth (the symmetry
// fallback or, with the fallback off, the located one), a detector that found nothing takes the
// located frame, and a correction beyond max_rotation_deg is kept only when the fit is trusted.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "face/frame_refine.hpp"
#include "face/locate_face.hpp"
#include "face/prepare_face.hpp"
#include "face/scan_quality.hpp"
#include "face_acquisition_fixture.hpp"

namespace mpuface {
namespace {

namespace acq = acquisition_test;

bool confirm_mentions(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// prepare_face's steps up to the frame decision, on subject 2 frontal1 (face_camera_preset): the
// adapted settings, the located face, its region cleaned, and the HK landmarks as prepare_face
// detects them (with a located face, the detector's own fallback is off). Measured: HK, 5.5 deg
// from the true landmarks' frame; the located frame 4.7 deg from it.
struct LocatedCapture {
  ScanQuality quality;
  FaceSettings settings;
  FaceLocation location;
  Scan clean;
  LandmarkResult hk;
  Eigen::Isometry3d truth;
  Eigen::Vector3d tip;
};

const LocatedCapture& located_capture() {
  static const LocatedCapture d = [] {
    const synth::Capture& c = acq::depth_capture(2, "frontal1");
    LocatedCapture out;
    out.quality = measure_scan(c.scan);
    out.settings = adapt_face_settings(FaceSettings{}, out.quality);
    out.location = locate_face(c.scan, out.quality, out.settings.locate);
    // The region replaces the scan only where it drops 15 % or more; not on a face-only scan.
    const Scan region = cut_face_region(c.scan, out.location, out.settings.locate);
    const bool cut = double(region.points.size()) <=
                     (1.0 - out.settings.locate.region_min_cut) * double(c.scan.points.size());
    out.clean = clean_scan(cut ? region : c.scan, "k", out.settings);
    LandmarkSettings detect = out.settings.landmarks;
    detect.fallback = false;
    out.hk = locate_landmarks(out.clean, out.settings.mpu, detect);
    out.truth = acq::truth_frame(c);
    out.tip = acq::truth(c, "nose_tip");
    return out;
  }();
  return d;
}

Eigen::Isometry3d turned_about_origin(const Eigen::Isometry3d& frame, int axis, double deg) {
  Eigen::Isometry3d r = Eigen::Isometry3d::Identity();
  r.linear() = Eigen::AngleAxisd(deg * 3.14159265358979323846 / 180.0, Eigen::Vector3d::Unit(axis))
                   .toRotationMatrix();
  return r * frame;  // about the canonical origin: the nose tip stays
}

TEST(FaceConfirmFrame, CorrectHkFrameIsKeptBitwise) {
  const LocatedCapture& d = located_capture();
  ASSERT_TRUE(d.location.found) << d.location.reason;
  ASSERT_EQ(d.hk.method, LandmarkMethod::kHk) << d.hk.reason;
  ASSERT_LT(acq::angle_between(d.hk.to_canonical, d.truth), 8.0);
  LandmarkResult lm = d.hk;
  confirm_or_replace_frame(lm, d.location, d.quality, d.clean, d.settings);
  EXPECT_EQ(lm.method, LandmarkMethod::kHk);
  EXPECT_TRUE(lm.to_canonical.matrix() == d.hk.to_canonical.matrix());
  EXPECT_TRUE(lm.nose_tip.position == d.hk.nose_tip.position);
  EXPECT_TRUE(lm.right_eye_inner.position == d.hk.right_eye_inner.position);
  EXPECT_TRUE(lm.left_eye_inner.position == d.hk.left_eye_inner.position);
  EXPECT_EQ(lm.reason, d.hk.reason);
  EXPECT_EQ(lm.confidence, d.hk.confidence);
}

// Turned 40 deg about the canonical y (yaw) and z (roll) axes: the mean face turns it back by
// ~40 deg (> 20), so it is replaced. Measured: the symmetry fallback wins (4.5 deg from the
// truth, inliers 1.00); with the fallback off, the located frame (method reference).
TEST(FaceConfirmFrame, HkFrameTurned40DegIsReplaced) {
  const LocatedCapture& d = located_capture();
  ASSERT_EQ(d.hk.method, LandmarkMethod::kHk) << d.hk.reason;
  const std::pair<int, double> turns[] = {{1, 40.0}, {2, -40.0}};
  for (const auto& [axis, deg] : turns) {
    SCOPED_TRACE(::testing::Message() << "axis " << axis << ", " << deg << " deg");
    LandmarkResult lm = d.hk;
    lm.to_canonical = turned_about_origin(d.hk.to_canonical, axis, deg);
    confirm_or_replace_frame(lm, d.location, d.quality, d.clean, d.settings);
    const double after = acq::angle_between(lm.to_canonical, d.truth);
    std::printf("[ confirm  ] HK turned %+.0f deg about axis %d: %s, %.2f deg from the truth\n",
                deg, axis, landmark_method_name(lm.method), after);
    EXPECT_TRUE(lm.method == LandmarkMethod::kReference || lm.method == LandmarkMethod::kFallback)
        << landmark_method_name(lm.method);
    EXPECT_LT(after, 8.0);
    EXPECT_LT((lm.to_canonical * d.tip).norm(), 6.0);
    EXPECT_TRUE(confirm_mentions(lm.reason, " deg from the mean face (limit 20 deg), rejected"))
        << lm.reason;
    EXPECT_LT((lm.to_canonical * lm.nose_tip.position).norm(), 1e-6);  // the tip is the origin
    EXPECT_EQ(lm.fine_samples.size(), d.hk.fine_samples.size());       // kept for render
    EXPECT_EQ(lm.coarse_samples.size(), d.hk.coarse_samples.size());
  }

  // Without the fallback only the located frame is offered.
  FaceSettings no_fallback = d.settings;
  no_fallback.landmarks.fallback = false;
  LandmarkResult lm = d.hk;
  lm.to_canonical = turned_about_origin(d.hk.to_canonical, 1, 40.0);
  confirm_or_replace_frame(lm, d.location, d.quality, d.clean, no_fallback);
  EXPECT_EQ(lm.method, LandmarkMethod::kReference);
  EXPECT_LT(acq::angle_between(lm.to_canonical, d.truth), 8.0);
  EXPECT_LT((lm.to_canonical * d.tip).norm(), 6.0);
  EXPECT_TRUE(confirm_mentions(lm.reason, " deg from the mean face (limit 20 deg), rejected"))
      << lm.reason;
  EXPECT_TRUE(confirm_mentions(lm.reason, d.location.reason)) << lm.reason;
  EXPECT_TRUE(lm.nose_tip.found);
  EXPECT_EQ(lm.nose_tip.confidence, d.location.confidence);
  EXPECT_FALSE(lm.right_eye_inner.found);  // placeholders: the mean face's
  EXPECT_FALSE(lm.left_eye_inner.found);
  EXPECT_EQ(lm.confidence, d.location.confidence);
  EXPECT_LT((lm.to_canonical * lm.nose_tip.position).norm(), 1e-6);

  // The check off: the turned HK frame stays, as it is.
  FaceSettings unchecked = d.settings;
  unchecked.check_hk_frame = false;
  LandmarkResult kept = d.hk;
  kept.to_canonical = turned_about_origin(d.hk.to_canonical, 1, 40.0);
  const Eigen::Matrix4d before = kept.to_canonical.matrix();
  confirm_or_replace_frame(kept, d.location, d.quality, d.clean, unchecked);
  EXPECT_EQ(kept.method, LandmarkMethod::kHk);
  EXPECT_TRUE(kept.to_canonical.matrix() == before);

  // The margin decides between an HK frame over the limit and a better-fitting other frame: at
  // the default (0.15) the turned frame fits too much worse and goes (above); with a margin no
  // fit difference can exceed, it stays as it is, and the reason says why.
  FrameRefineSettings lenient;
  lenient.hk_keep_margin = 1.0;
  LandmarkResult stays = d.hk;
  stays.to_canonical = turned_about_origin(d.hk.to_canonical, 1, 40.0);
  confirm_or_replace_frame(stays, d.location, d.quality, d.clean, d.settings, lenient);
  EXPECT_EQ(stays.method, LandmarkMethod::kHk);
  EXPECT_TRUE(stays.to_canonical.matrix() == before);
  EXPECT_TRUE(confirm_mentions(stays.reason, ", kept: it fits ")) << stays.reason;
}

// A detector that found nothing takes the located frame (or the fallback where the mean face
// fits that better), near the truth.
TEST(FaceConfirmFrame, NoLandmarksTakeTheLocatedFrame) {
  const LocatedCapture& d = located_capture();
  FaceSettings no_fallback = d.settings;
  no_fallback.landmarks.fallback = false;
  LandmarkResult none;
  none.reason = "nothing found";
  none.fine_samples = d.hk.fine_samples;
  confirm_or_replace_frame(none, d.location, d.quality, d.clean, no_fallback);
  EXPECT_EQ(none.method, LandmarkMethod::kReference);
  EXPECT_TRUE(none.ok());
  EXPECT_LT(acq::angle_between(none.to_canonical, d.truth), 8.0);
  EXPECT_TRUE(confirm_mentions(none.reason, "nothing found; face located: ")) << none.reason;
  EXPECT_TRUE(confirm_mentions(none.reason, "frame refined against the mean face")) << none.reason;

  LandmarkResult empty;  // no reason given: "no landmarks"
  empty.fine_samples = d.hk.fine_samples;
  confirm_or_replace_frame(empty, d.location, d.quality, d.clean, d.settings);
  EXPECT_TRUE(empty.method == LandmarkMethod::kReference ||
              empty.method == LandmarkMethod::kFallback);
  EXPECT_TRUE(confirm_mentions(empty.reason, "no landmarks; ")) << empty.reason;
  EXPECT_LT(acq::angle_between(empty.to_canonical, d.truth), 8.0);
}

// The correct HK frame turned 35 deg about y: the refinement brings it back (measured: a 35.4
// deg correction, inliers 0.996, 1.1 deg from the HK frame). That is above max_rotation_deg
// (30), and kept because the fit is above trust_inlier_fraction (0.7); without the trust it is
// rejected as too large and the input frame is returned.
TEST(FaceConfirmFrame, LargeCorrectionIsKeptOnlyWhenTheFitIsTrusted) {
  const LocatedCapture& d = located_capture();
  ASSERT_EQ(d.hk.method, LandmarkMethod::kHk) << d.hk.reason;
  const Eigen::Isometry3d start = turned_about_origin(d.hk.to_canonical, 1, 35.0);
  FrameRefineSettings s;
  const FrameRefinement trusted = refine_frame_to_reference(d.clean, start, s);
  EXPECT_TRUE(trusted.accepted) << trusted.note;
  EXPECT_GT(trusted.rotation_deg, s.max_rotation_deg);
  EXPECT_GE(trusted.inlier_fraction, s.trust_inlier_fraction);
  EXPECT_LT(acq::angle_between(trusted.to_canonical, d.hk.to_canonical), 3.0);
  EXPECT_TRUE(confirm_mentions(trusted.note, "frame refined against the mean face"))
      << trusted.note;

  s.trust_inlier_fraction = 1.01;  // never trusted
  const FrameRefinement refused = refine_frame_to_reference(d.clean, start, s);
  EXPECT_FALSE(refused.accepted);
  EXPECT_TRUE(refused.to_canonical.matrix() == start.matrix());
  EXPECT_EQ(refused.rotation_deg, trusted.rotation_deg);  // the same ICP, another verdict
  EXPECT_TRUE(confirm_mentions(refused.note, "frame refinement rejected: correction too large"))
      << refused.note;
}

}  // namespace
}  // namespace mpuface
