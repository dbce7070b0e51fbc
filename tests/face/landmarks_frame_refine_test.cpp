// Fallback frames refined against the mean face (host/face/frame_refine.hpp): the reference
// is in the HK frame, pitched captures whose fallback frame is off come back to their HK frame,
// a frame turned far off is recovered, HK results and non-faces are left alone, and a fallback
// template still matches its subject's HK probes end to end.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

#include "enroll/enroll.hpp"
#include "face/detect_parts.hpp"
#include "face/frame_refine.hpp"
#include "face/probe.hpp"
#include "landmarks_frame_test_util.hpp"
#include "match/matcher.hpp"

namespace mpuface {
namespace {

using Eigen::Isometry3d;
using Eigen::Vector3d;

using frame_test::angle_between;
using frame_test::capture;
using frame_test::truth_frame;

// How far two frames put the same upper face apart: the RMS over the scan's upper-face points
// (cropped in `b`) of the distance between their canonical coordinates in `a` and in `b`, mm.
double rms_apart(const Scan& scan, const Isometry3d& a, const Isometry3d& b) {
  const Scan crop = crop_upper_face(scan, b);
  const Isometry3d b_to_a = a * b.inverse();
  double sum = 0;
  for (const Eigen::Vector3f& p : crop.points) {
    sum += (b_to_a * p.cast<double>() - p.cast<double>()).squaredNorm();
  }
  return std::sqrt(sum / static_cast<double>(crop.points.size()));
}

// One capture with its HK result and the fallback forced on the same samples.
struct BothFrames {
  Scan clean;
  LandmarkResult hk, fallback;
  Isometry3d truth;
};

BothFrames both_frames(int subject, const std::string& category) {
  const synth::Capture c = capture(subject, category);
  BothFrames b;
  b.clean = clean_scan(c.scan, category, {});
  b.hk = locate_landmarks(b.clean, face_mpu_settings());
  std::string why;
  EXPECT_TRUE(landmarks_detail::symmetry_fallback(
      b.hk.fine_samples, landmarks_detail::forward_axis(b.clean), {}, b.fallback, why))
      << why;
  b.truth = truth_frame(c);
  return b;
}

TEST(LandmarksFrameRefine, ReferenceIsTheMeanFaceInTheHkFrame) {
  const Scan& ref = reference_upper_face();
  ASSERT_GT(ref.points.size(), 3000u);
  ASSERT_EQ(ref.normals.size(), ref.points.size());
  // HK frame: the nose tip at the origin (the most protruding point lies there), the face
  // mirror-symmetric about x = 0, y up (the brows above the tip), z out of the face.
  Vector3d mean = Vector3d::Zero();
  Eigen::Vector3f top = ref.points.front();
  float lo_y = 1e9f, hi_y = -1e9f;
  for (const Eigen::Vector3f& p : ref.points) {
    mean += p.cast<double>();
    if (p.z() > top.z()) top = p;
    lo_y = std::min(lo_y, p.y());
    hi_y = std::max(hi_y, p.y());
  }
  mean /= static_cast<double>(ref.points.size());
  EXPECT_LT(top.norm(), 3.0f) << top.transpose();
  EXPECT_LT(std::abs(mean.x()), 2.0) << mean.transpose();
  EXPECT_GT(mean.y(), 10.0);   // more forehead than nose base
  EXPECT_LT(mean.z(), -10.0);  // everything lies behind the tip
  EXPECT_GT(hi_y, 60.0f);
  EXPECT_LT(lo_y, -20.0f);
  EXPECT_EQ(&reference_upper_face(), &ref);  // built once
}

// Measured (seed 3): the fallback frame is 6.6-13.2 deg and 4.2-9.7 mm RMS from the HK
// frame of the same pitched scan; refined, 1.1-2.4 deg and 1.2-3.2 mm.
TEST(LandmarksFrameRefine, PitchedFallbackFramesMoveToTheHkFrame) {
  double before_deg = 0, after_deg = 0;
  for (int subject : {1, 2}) {
    for (const char* category : {"arriba", "abajo"}) {
      SCOPED_TRACE(std::to_string(subject) + " " + category);
      const BothFrames b = both_frames(subject, category);
      ASSERT_EQ(b.hk.method, LandmarkMethod::kHk) << b.hk.reason;
      ASSERT_LT(angle_between(b.hk.to_canonical, b.truth), 8.0);  // HK found the right face
      const FrameRefinement r = refine_frame_to_reference(b.clean, b.fallback.to_canonical);
      ASSERT_TRUE(r.accepted) << r.note;
      const double fb_deg = angle_between(b.fallback.to_canonical, b.hk.to_canonical);
      const double fb_mm = rms_apart(b.clean, b.fallback.to_canonical, b.hk.to_canonical);
      const double deg = angle_between(r.to_canonical, b.hk.to_canonical);
      const double mm = rms_apart(b.clean, r.to_canonical, b.hk.to_canonical);
      std::printf(
          "[ frame    ] %d %-6s fallback vs HK %4.1f deg %4.1f mm; refined %4.1f deg %4.1f mm\n",
          subject, category, fb_deg, fb_mm, deg, mm);
      EXPECT_GT(fb_deg, 5.0);  // the problem is there ...
      EXPECT_LT(deg, 3.5);     // ... and gone
      EXPECT_LT(deg, 0.5 * fb_deg);
      EXPECT_LT(mm, 4.0);
      EXPECT_LT(mm, fb_mm);
      before_deg += fb_deg;
      after_deg += deg;
    }
  }
  EXPECT_LT(after_deg, 0.3 * before_deg);
}

// A frame turned 20 degrees in pitch and 10 in yaw and moved 6 mm (far outside the matcher's
// basin) is brought back next to the HK frame: kd-tree correspondences have a wide basin.
TEST(LandmarksFrameRefine, RecoversAFrameTurnedFarOff) {
  const BothFrames b = both_frames(2, "frontal2");
  ASSERT_EQ(b.hk.method, LandmarkMethod::kHk) << b.hk.reason;
  constexpr double kDeg = std::numbers::pi / 180.0;
  Isometry3d off = Isometry3d::Identity();
  off.linear() = (Eigen::AngleAxisd(20 * kDeg, Vector3d::UnitX()) *
                  Eigen::AngleAxisd(10 * kDeg, Vector3d::UnitY()))
                     .toRotationMatrix();
  off.translation() = Vector3d(2, -4, 4);
  const Isometry3d start = off * b.hk.to_canonical;
  ASSERT_GT(angle_between(start, b.hk.to_canonical), 20.0);
  const FrameRefinement r = refine_frame_to_reference(b.clean, start);
  ASSERT_TRUE(r.accepted) << r.note;
  const double deg = angle_between(r.to_canonical, b.hk.to_canonical);
  const double mm = rms_apart(b.clean, r.to_canonical, b.hk.to_canonical);
  std::printf("[ frame    ] turned 22 deg, 6 mm off: refined %.1f deg %.1f mm from HK; %s\n", deg,
              mm, r.note.c_str());
  EXPECT_LT(deg, 4.0);
  EXPECT_LT(mm, 4.0);
  EXPECT_GT(r.inlier_fraction, 0.9);
}

TEST(LandmarksFrameRefine, LeavesHkAndFailedResultsAlone) {
  for (LandmarkMethod m : {LandmarkMethod::kHk, LandmarkMethod::kNone}) {
    LandmarkResult lm;
    lm.method = m;
    lm.to_canonical.translation() = Vector3d(1, 2, 3);
    lm.reason = "untouched";
    EXPECT_FALSE(refine_fallback_landmarks(lm, Scan{}));  // no scan needed: nothing is done
    EXPECT_TRUE(lm.to_canonical.isApprox(Isometry3d(Eigen::Translation3d(1, 2, 3))));
    EXPECT_EQ(lm.reason, "untouched");
  }
}

// A flat plate of face size is not a face: the ICP finds the mean face for few of its points.
TEST(LandmarksFrameRefine, RejectsNonFacesAndKeepsTheFrame) {
  Scan plate;
  for (int i = -50; i <= 50; i += 2) {
    for (int j = -40; j <= 70; j += 2) {
      plate.points.emplace_back(float(i), float(j), -15.0f);
      plate.normals.emplace_back(0.0f, 0.0f, 1.0f);
    }
  }
  const FrameRefinement r = refine_frame_to_reference(plate, Isometry3d::Identity());
  std::printf("[ frame    ] plate: %s\n", r.note.c_str());
  EXPECT_FALSE(r.accepted);
  EXPECT_TRUE(r.to_canonical.isApprox(Isometry3d::Identity()));
  EXPECT_NE(r.note.find("rejected"), std::string::npos) << r.note;

  Scan bare = plate;
  bare.normals.clear();
  const FrameRefinement n = refine_frame_to_reference(bare, Isometry3d::Identity());
  EXPECT_FALSE(n.accepted);
  EXPECT_NE(n.note.find("no normals"), std::string::npos) << n.note;

  Scan few;  // a handful of points: the crop keeps fewer than the ICP needs
  for (int i = 0; i < 20; ++i) {
    few.points.emplace_back(float(i), 0.0f, 0.0f);
    few.normals.emplace_back(0.0f, 0.0f, 1.0f);
  }
  const FrameRefinement f = refine_frame_to_reference(few, Isometry3d::Identity());
  EXPECT_FALSE(f.accepted);
  EXPECT_NE(f.note.find("crop keeps"), std::string::npos) << f.note;
}

// Subject 5 looking down (seed 3) falls back naturally (no eye pair passes); enrolled with the
// refinement, it matches the subject's neutral HK probe and not another subject's. Measured:
// genuine 0.926 refined, 0.909 without (the frame moved by 9.7 deg); impostor 0.434.
TEST(LandmarksFrameRefine, FallbackTemplateMatchesItsSubjectEndToEnd) {
  const synth::Capture gallery = capture(5, "abajo");
  const EnrollResult e = build_template(gallery.scan, "cara5_abajo", 1);
  // No HK triple: the symmetry fallback or the located frame (the better fit), refined.
  ASSERT_TRUE(e.landmarks == LandmarkMethod::kFallback || e.landmarks == LandmarkMethod::kReference)
      << e.landmark_note;
  EXPECT_NE(e.landmark_note.find("frame refined against the mean face"), std::string::npos)
      << e.landmark_note;
  // The placeholder eye corners keep their canonical coordinates in the new frame (fallback.cpp).
  EXPECT_LT((e.tmpl.meta.landmarks.at("left_eye_inner").position - Eigen::Vector3f(16.5f, 30, -30))
                .norm(),
            1e-3f);
  EXPECT_LT(e.tmpl.meta.landmarks.at("nose_tip").position.norm(), 1e-3f);  // the new origin
  // The probe side refines the same way.
  const PreparedProbe same = prepare_probe(gallery.scan, "cara5_abajo");
  EXPECT_NE(same.landmarks.reason.find("frame refined"), std::string::npos);
  Isometry3d enrolled;
  enrolled.matrix() = e.tmpl.meta.canonical.cast<double>();
  EXPECT_LT(angle_between(same.to_canonical, enrolled), 1.0);
  EXPECT_LT((same.to_canonical.translation() - enrolled.translation()).norm(), 1.0);

  const PreparedProbe genuine = prepare_probe(capture(5, "frontal2").scan, "cara5_frontal2");
  const PreparedProbe impostor = prepare_probe(capture(1, "frontal2").scan, "cara1_frontal2");
  ASSERT_EQ(genuine.landmarks.method, LandmarkMethod::kHk);
  const auto matcher = make_matcher("adaptive-cpu");
  matcher->prepare({GalleryItem{&e.tmpl, &e.registered}});
  const MatchResult g = matcher->match(genuine.scan, 0, Isometry3d::Identity(), {});
  const MatchResult i = matcher->match(impostor.scan, 0, Isometry3d::Identity(), {});
  std::printf("[ match    ] fallback template: genuine %.3f, impostor %.3f (%s)\n", g.score,
              i.score, e.landmark_note.c_str());
  EXPECT_GT(g.score, 0.85);
  EXPECT_LT(i.score, g.score - 0.3);  // measured 0.434: the built-in identities are alike
}

}  // namespace
}  // namespace mpuface
