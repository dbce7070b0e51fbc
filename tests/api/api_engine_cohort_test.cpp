// The Engine with a gallery cohort (gallery/enroll/cohort.hpp): an enrollment stores the new
// template's statistics against the cohort in its own transaction, removal drops the subject's
// member probe, and identify / verify report the normalised score beside the raw one (equal to
// it while the templates have fewer impostors than the normalisation needs).
#include <gtest/gtest.h>

#include "api_engine_test_util.hpp"
#include "enroll/cohort.hpp"
#include "store/gallery_store.hpp"

namespace mpuface {
namespace {

using testing::copy_base_gallery;
using testing::engine_scan;
using testing::subject_name;

TEST(EngineCohort, EnrollMeasuresTheNewTemplateAndRemoveDropsItsMember) {
  const std::filesystem::path db = copy_base_gallery("cohort");
  {
    GalleryStore store = GalleryStore::open(db, false);
    const CohortBuild b = build_cohort(store, {});
    EXPECT_EQ(b.members, 3u);
  }
  std::unique_ptr<Engine> e;
  ASSERT_TRUE(Engine::open(db.string(), {}, e).ok());
  Enrollment r;
  ASSERT_TRUE(e->enroll(engine_scan(4, "frontal1"), subject_name(4), r).ok());
  {
    const GalleryStore store = GalleryStore::open(db, false);
    const auto norms = store.template_norms();
    ASSERT_EQ(norms.size(), 4u);
    EXPECT_EQ(norms.back().first, r.template_id);
    EXPECT_EQ(norms.back().second.members, 3u);  // every member is an impostor of s4
    EXPECT_GT(norms.back().second.sd, 0.0);
  }
  IdentifyResult id;
  ASSERT_TRUE(e->identify(engine_scan(2, "frontal2"), 0, id).ok());
  ASSERT_EQ(id.candidates.size(), 4u);
  EXPECT_EQ(id.candidates.front().subject, subject_name(2));
  for (const RankedCandidate& c : id.candidates) {
    EXPECT_EQ(c.normalised_score, c.score);  // 2-3 impostors a template: too few to normalise
  }
  VerifyResult v;
  ASSERT_TRUE(e->verify(engine_scan(2, "frontal2"), subject_name(2), v).ok());
  EXPECT_EQ(v.normalised_score, v.score);

  ASSERT_TRUE(e->remove(subject_name(1)).ok());
  const GalleryStore store = GalleryStore::open(db, false);
  EXPECT_EQ(store.cohort_info().members, 2u);
  EXPECT_EQ(store.template_norms().size(), 3u);
}

// A calibrated gallery (`mpuface calibrate`): verify accepts at its threshold and identify
// decides at its identification threshold, saying so; with use_calibration off, or before the
// calibration, both use EngineSettings::verify_threshold.
TEST(EngineCohort, DecisionsUseTheGallerysCalibration) {
  const std::filesystem::path db = copy_base_gallery("calibrated");
  std::unique_ptr<Engine> e;
  ASSERT_TRUE(Engine::open(db.string(), {}, e).ok());
  VerifyResult v;
  ASSERT_TRUE(e->verify(engine_scan(2, "frontal2"), subject_name(2), v).ok());
  EXPECT_FALSE(v.calibrated);
  EXPECT_EQ(v.threshold, EngineSettings{}.verify_threshold);
  IdentifyResult id;
  ASSERT_TRUE(e->identify(engine_scan(2, "frontal2"), 0, id).ok());
  EXPECT_FALSE(id.calibrated);
  EXPECT_EQ(id.decision_threshold, EngineSettings{}.verify_threshold);
  EXPECT_EQ(id.decision_score, id.candidates.front().normalised_score);  // uncalibrated
  EXPECT_EQ(id.mate_found, id.candidates.front().normalised_score >= id.decision_threshold);

  GalleryCalibration c;
  {
    GalleryStore store = GalleryStore::open(db, false);
    CohortSettings settings;
    settings.targets = {0.2, 0.4};
    c = build_cohort(store, settings).calibration;  // another connection: the Engine reloads
  }
  ASSERT_TRUE(e->verify(engine_scan(2, "frontal2"), subject_name(2), v).ok());
  EXPECT_TRUE(v.calibrated);
  EXPECT_EQ(v.threshold, c.verify_threshold);
  EXPECT_EQ(v.accepted, v.score >= c.verify_threshold);
  ASSERT_TRUE(e->identify(engine_scan(2, "frontal2"), 0, id).ok());
  EXPECT_TRUE(id.calibrated);
  EXPECT_EQ(id.decision_threshold, c.identify_threshold);
  // Calibrated: on the per-probe normalised score of the whole candidate list (this small
  // gallery has fewer than 5 other subjects: the top score itself).
  ASSERT_LT(id.candidates.size(), 6u);
  EXPECT_EQ(id.decision_score, id.candidates.front().normalised_score);
  EXPECT_EQ(id.mate_found, id.decision_score >= c.identify_threshold);
  EXPECT_TRUE(id.mate_found) << "a genuine frontal capture of the built-in face";
  // The decision reads the whole candidate list, whatever k returns.
  IdentifyResult one;
  ASSERT_TRUE(e->identify(engine_scan(2, "frontal2"), 1, one).ok());
  EXPECT_EQ(one.candidates.size(), 1u);
  EXPECT_EQ(one.decision_score, id.decision_score);
  EXPECT_EQ(one.mate_found, id.mate_found);

  EngineSettings off;
  off.use_calibration = false;
  off.verify_threshold = 0.5;
  std::unique_ptr<Engine> e2;
  ASSERT_TRUE(Engine::open(db.string(), off, e2).ok());
  ASSERT_TRUE(e2->verify(engine_scan(2, "frontal2"), subject_name(2), v).ok());
  EXPECT_FALSE(v.calibrated);
  EXPECT_EQ(v.threshold, 0.5);
}

}  // namespace
}  // namespace mpuface
