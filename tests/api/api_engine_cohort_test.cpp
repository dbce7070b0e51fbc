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

}  // namespace
}  // namespace mpuface
