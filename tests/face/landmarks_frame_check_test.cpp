// HK frames checked against the mean face (check_and_refine_frame, host/face/
// frame_refine.hpp): a misdetected HK frame of the built-in model gives way to the refined
// symmetry fallback, a correct one is kept bit for bit, and the misdetected template matches its
// subject end to end again.
#include <gtest/gtest.h>

#include <cstdio>
#include <map>
#include <string>

#include "enroll/enroll.hpp"
#include "face/frame_refine.hpp"
#include "face/probe.hpp"
#include "landmarks_frame_test_util.hpp"
#include "match/matcher.hpp"

namespace mpuface {
namespace {

using Eigen::Isometry3d;
using frame_test::angle_between;
using frame_test::capture;

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// A capture with its landmarks as enrollment finds them (full fit, detect_landmarks).
struct CheckedFrame {
  Scan clean;
  LandmarkResult lm;
  Isometry3d truth;
};

const CheckedFrame& detected(int subject, const std::string& category) {
  static std::map<std::string, CheckedFrame> cache;  // the tests run one after another
  const std::string key = std::to_string(subject) + category;
  if (auto it = cache.find(key); it != cache.end()) return it->second;
  const synth::Capture c = capture(subject, category);
  CheckedFrame d;
  d.clean = clean_scan(c.scan, category, {});
  const MpuImplicit mpu = MpuImplicit::fit(d.clean.points, d.clean.normals, face_mpu_settings());
  d.lm = detect_landmarks(mpu, d.clean);
  d.truth = frame_test::truth_frame(c);
  return cache.emplace(key, std::move(d)).first->second;
}

// Seed 3 subjects 4 and 5 frontal1: HK takes a wrong triple (measured 64.1 and 40.9 deg from
// the true landmarks' frame; the mean face turns them by 64.3 and 48.0 deg). The fallback,
// refined, lands 0.3 and 6.4 deg from it; subject 5's correct HK frames lie 5.3-7.1 deg from
// theirs too (the HK frame is the symmetry plane's, the truth the landmark triangle's).
TEST(LandmarksFrameRefine, MisdetectedHkFrameGivesWayToTheFallback) {
  for (int subject : {4, 5}) {
    SCOPED_TRACE(subject);
    const CheckedFrame& d = detected(subject, "frontal1");
    ASSERT_EQ(d.lm.method, LandmarkMethod::kHk) << d.lm.reason;
    const double before = angle_between(d.lm.to_canonical, d.truth);
    ASSERT_GT(before, 30.0);  // the problem is there
    LandmarkResult lm = d.lm;
    check_and_refine_frame(lm, d.clean, EnrollSettings{});
    const double after = angle_between(lm.to_canonical, d.truth);
    std::printf("[ check    ] subject %d frontal1: HK %.1f deg from the truth, now %.1f (%s)\n",
                subject, before, after, lm.reason.c_str());
    EXPECT_EQ(lm.method, LandmarkMethod::kFallback);
    EXPECT_TRUE(contains(lm.reason, "HK frame rejected: ")) << lm.reason;
    EXPECT_TRUE(contains(lm.reason, " deg from the mean face (limit 20 deg)")) << lm.reason;
    EXPECT_TRUE(contains(lm.reason, "frame refined against the mean face")) << lm.reason;
    EXPECT_LT(after, 8.0);
    EXPECT_LT((lm.to_canonical * lm.nose_tip.position).norm(), 1e-6);  // the new origin
    EXPECT_EQ(lm.fine_samples.size(), d.lm.fine_samples.size());  // the samples stay for render
  }
}

// Correct HK frames (subject 4 frontal2: the mean face turns it 5.2 deg) are never refined; a
// misdetected one is kept when the check is off, or when no fallback may replace it.
TEST(LandmarksFrameRefine, KeptHkFramesAreUnchangedBitwise) {
  const auto same = [](const LandmarkResult& a, const LandmarkResult& b) {
    EXPECT_EQ(a.method, b.method);
    EXPECT_TRUE(a.to_canonical.matrix() == b.to_canonical.matrix());  // exact, not approximate
    EXPECT_TRUE(a.nose_tip.position == b.nose_tip.position);
    EXPECT_TRUE(a.right_eye_inner.position == b.right_eye_inner.position);
    EXPECT_TRUE(a.left_eye_inner.position == b.left_eye_inner.position);
  };
  const CheckedFrame& good = detected(4, "frontal2");
  ASSERT_EQ(good.lm.method, LandmarkMethod::kHk) << good.lm.reason;
  ASSERT_LT(angle_between(good.lm.to_canonical, good.truth), 8.0);
  LandmarkResult lm = good.lm;
  check_and_refine_frame(lm, good.clean, EnrollSettings{});
  same(lm, good.lm);
  EXPECT_EQ(lm.reason, good.lm.reason);

  const CheckedFrame& wrong = detected(4, "frontal1");
  EnrollSettings off;
  off.check_hk_frame = false;
  lm = wrong.lm;
  check_and_refine_frame(lm, wrong.clean, off);
  same(lm, wrong.lm);
  EXPECT_EQ(lm.reason, wrong.lm.reason);

  EnrollSettings no_fallback;
  no_fallback.landmarks.fallback = false;
  lm = wrong.lm;
  check_and_refine_frame(lm, wrong.clean, no_fallback);
  same(lm, wrong.lm);
  EXPECT_TRUE(contains(lm.reason, "HK frame rejected: ")) << lm.reason;
  EXPECT_TRUE(contains(lm.reason, "but kept: no symmetry fallback (the fallback is off)"))
      << lm.reason;

  LandmarkResult none;  // a failure stays a failure
  none.reason = "nothing";
  check_and_refine_frame(none, Scan{}, EnrollSettings{});
  EXPECT_EQ(none.method, LandmarkMethod::kNone);
  EXPECT_EQ(none.reason, "nothing");
}

// Subject 4's frontal1 template against its frontal2 probe (HK, correct). Measured with the
// adaptive CPU matcher: 0.034 with the misdetected HK frame, 0.952 with the check.
TEST(LandmarksFrameRefine, CheckedTemplateMatchesItsSubjectEndToEnd) {
  const synth::Capture gallery = capture(4, "frontal1");
  const PreparedProbe probe = prepare_probe(capture(4, "frontal2").scan, "cara4_frontal2");
  ASSERT_EQ(probe.landmarks.method, LandmarkMethod::kHk) << probe.landmarks.reason;
  const auto score = [&](const EnrollSettings& s, EnrollResult& e) {
    e = build_template(gallery.scan, "cara4_frontal1", 1, s);
    const auto matcher = make_matcher("adaptive-cpu");
    matcher->prepare({GalleryItem{&e.tmpl, &e.registered}});
    return matcher->match(probe.scan, 0, Isometry3d::Identity(), {}).score;
  };
  EnrollResult checked, unchecked;
  const double with = score(EnrollSettings{}, checked);
  EnrollSettings off;
  off.check_hk_frame = false;
  const double without = score(off, unchecked);
  std::printf("[ match    ] subject 4: genuine %.3f checked (%s), %.3f unchecked\n", with,
              checked.landmark_note.c_str(), without);
  // The rejected HK frame gives way to the symmetry fallback or the located frame, whichever
  // the mean face fits better.
  EXPECT_TRUE(checked.landmarks == LandmarkMethod::kFallback ||
              checked.landmarks == LandmarkMethod::kReference)
      << landmark_method_name(checked.landmarks);
  EXPECT_TRUE(contains(checked.landmark_note, "rejected")) << checked.landmark_note;
  EXPECT_EQ(unchecked.landmarks, LandmarkMethod::kHk);
  EXPECT_GT(with, 0.8);
  EXPECT_LT(without, 0.3);
}

}  // namespace
}  // namespace mpuface
