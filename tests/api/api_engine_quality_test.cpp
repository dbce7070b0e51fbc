// The quality record (mpuface/quality.hpp) that the Engine returns with identify, verify and
// enroll, and keeps with each template (Engine::templates): a clean built-in scan is good; a probe
// on which the HK landmark detector cannot succeed gets its frame from the mean face and is weak.
#include <gtest/gtest.h>

#include "api/engine_testing.hpp"
#include "api_engine_test_util.hpp"
#include "face_acquisition_fixture.hpp"
#include "mpuface/engine.hpp"

namespace mpuface {
namespace {

using testing::base_gallery;
using testing::copy_base_gallery;
using testing::engine_scan;

std::unique_ptr<Engine> open_for_quality(const std::filesystem::path& db) {
  EngineSettings s;
  s.matcher = "kdtree";  // the matcher plays no part in the quality
  std::unique_ptr<Engine> e;
  const Status st = Engine::open(db.string(), s, e);
  EXPECT_TRUE(st.ok()) << st.message;
  return e;
}

// What the scan's measurement gives a built-in capture (gavabdb preset: ~1 mm laser spacing).
void expect_measured(const AcquisitionQuality& q, const Scan& scan) {
  EXPECT_EQ(q.points, scan.points.size());
  EXPECT_GT(q.spacing_mm, 0.2);
  EXPECT_LT(q.spacing_mm, 4.0);
  EXPECT_GE(q.depth_step_mm, 0.0);
  EXPECT_GT(q.noise_mm, 0.0);
  EXPECT_GE(q.location_confidence, 0.0);
  EXPECT_LE(q.location_confidence, 1.0);
}

void expect_same_quality(const AcquisitionQuality& a, const AcquisitionQuality& b) {
  EXPECT_EQ(a.landmark_method, b.landmark_method);
  EXPECT_EQ(a.landmark_confidence, b.landmark_confidence);
  EXPECT_EQ(a.fallback_used, b.fallback_used);
  EXPECT_EQ(a.face_located, b.face_located);
  EXPECT_EQ(a.location_confidence, b.location_confidence);
  EXPECT_EQ(a.spacing_mm, b.spacing_mm);
  EXPECT_EQ(a.depth_step_mm, b.depth_step_mm);
  EXPECT_EQ(a.noise_mm, b.noise_mm);
  EXPECT_EQ(a.points, b.points);
  EXPECT_EQ(a.weak, b.weak);
}

TEST(ApiEngine, ACleanProbeIsGoodWithHkLandmarks) {
  const std::unique_ptr<Engine> e = open_for_quality(base_gallery());
  const Scan probe = engine_scan(2, "frontal2");
  IdentifyResult r;
  const Status st = e->identify(probe, 0, r);
  ASSERT_TRUE(st.ok()) << st.message;
  const AcquisitionQuality& q = r.quality;
  EXPECT_EQ(q.landmark_method, "hk");
  EXPECT_FALSE(q.fallback_used);
  EXPECT_GT(q.landmark_confidence, 0.0);
  EXPECT_LE(q.landmark_confidence, 1.0);
  EXPECT_LE(q.noise_mm, kWeakNoiseMm);
  EXPECT_FALSE(q.weak);
  EXPECT_EQ(q.weak, weak_acquisition(q));
  expect_measured(q, probe);

  VerifyResult v;  // the same probe, the same preparation
  ASSERT_TRUE(e->verify(probe, "s2", v).ok());
  expect_same_quality(v.quality, q);
}

TEST(ApiEngine, AProbeWithoutHkLandmarksIsWeak) {
  const std::unique_ptr<Engine> e = open_for_quality(base_gallery());
  // No inner eye corners lie 200 mm apart: the HK detector finds no triple on any face, and the
  // frame comes from the symmetry search or the mean face registered to the scan, whichever the
  // mean face fits better.
  LandmarkSettings& lm = EngineTesting::probe_settings(*e).face.landmarks;
  lm.eye_distance_min_mm = 200.0f;
  lm.eye_distance_max_mm = 210.0f;
  const Scan probe = engine_scan(2, "frontal2");
  IdentifyResult r;
  Status st = e->identify(probe, 0, r);
  ASSERT_TRUE(st.ok()) << st.message;
  EXPECT_NE(r.quality.landmark_method, "hk");
  EXPECT_TRUE(r.quality.fallback_used);
  EXPECT_TRUE(r.quality.weak);

  // Without the symmetry search the mean face's registration gives the frame.
  lm.fallback = false;
  st = e->identify(probe, 0, r);
  ASSERT_TRUE(st.ok()) << st.message;
  const AcquisitionQuality& q = r.quality;
  EXPECT_EQ(q.landmark_method, "reference");
  EXPECT_TRUE(q.fallback_used);
  EXPECT_TRUE(q.face_located);
  EXPECT_GT(q.location_confidence, 0.0);
  EXPECT_TRUE(q.weak);
  EXPECT_LE(q.noise_mm, kWeakNoiseMm);  // weak for its frame alone
  expect_measured(q, probe);

  VerifyResult v;
  ASSERT_TRUE(e->verify(probe, "s2", v).ok());
  expect_same_quality(v.quality, q);
}

TEST(ApiEngine, EnrollmentsReturnAndKeepTheirScansQuality) {
  const std::filesystem::path db = copy_base_gallery("quality");
  const std::unique_ptr<Engine> e = open_for_quality(db);
  const Scan scan = engine_scan(4, "frontal1");
  Enrollment en;
  const Status st = e->enroll(scan, "s4", en, "s4.ply");
  ASSERT_TRUE(st.ok()) << st.message;
  EXPECT_EQ(en.quality.landmark_method, en.landmarks);
  EXPECT_EQ(en.quality.landmark_method, "hk");
  EXPECT_FALSE(en.quality.weak);
  expect_measured(en.quality, scan);

  std::vector<TemplateInfo> listed;
  ASSERT_TRUE(e->templates(listed).ok());
  ASSERT_EQ(listed.size(), 4u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(listed[i].subject, testing::subject_name(static_cast<int>(i) + 1));
    ASSERT_TRUE(listed[i].quality.has_value()) << listed[i].subject;
    EXPECT_GT(listed[i].quality->spacing_mm, 0.0);
  }
  const TemplateInfo& last = listed.back();
  EXPECT_EQ(last.template_id, en.template_id);
  EXPECT_EQ(last.subject, "s4");
  EXPECT_EQ(last.source_name, "s4.ply");
  EXPECT_FALSE(last.created.empty());
  ASSERT_TRUE(last.quality.has_value());
  expect_same_quality(*last.quality, en.quality);
}

// A capture of two faces side by side (acquisition_test::two_faces): the face search chooses one
// and offers the other, which stands out more, as another frame. The Engine matches the probe in
// both and says so.
TEST(ApiEngine, AProbeWhoseFrameIsUncertainIsMatchedInEveryFrame) {
  const std::unique_ptr<Engine> e = open_for_quality(base_gallery());
  const Scan two = acquisition_test::two_faces().scan;
  const Scan face = engine_scan(2, "frontal2");
  IdentifyResult r;
  Status st = e->identify(two, 0, r);
  ASSERT_TRUE(st.ok()) << st.message;
  EXPECT_GE(r.frames, 2u);
  EXPECT_FALSE(r.candidates.empty());
  VerifyResult v;
  ASSERT_TRUE(e->verify(two, "s2", v).ok());
  EXPECT_EQ(v.frames, r.frames);

  IdentifyResult one;  // a plain capture: no other frame
  ASSERT_TRUE(e->identify(face, 0, one).ok());
  EXPECT_EQ(one.frames, 1u);

  EngineTesting::probe_settings(*e).max_alternatives = 0;
  ASSERT_TRUE(e->identify(two, 0, r).ok());
  EXPECT_EQ(r.frames, 1u);
}

}  // namespace
}  // namespace mpuface
