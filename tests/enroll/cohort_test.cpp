// The cohort of the score normalisation (gallery/enroll/cohort.hpp) on built-in faces enrolled
// into a gallery: each template's statistics equal those of the pairwise matches done one by one
// (the oracle), genuine pairs are left out, the OpenCL matcher gives the CPU oracle's statistics,
// a later template's statistics come from the stored cohort, and a member probe is the probes'
// upper-face crop at their spacing.
#include <cmath>

#include <gtest/gtest.h>

#include "enroll/cohort.hpp"
#include "enroll/enroll_batch.hpp"
#include "enrolled_face.hpp"
#include "face/crop.hpp"
#include "match/matchers.hpp"
#include "mpuface/scan_io.hpp"
#include "store/gallery_load.hpp"
#include "synth/capture.hpp"
#include "synth/face_model.hpp"
#include "test_util.hpp"

namespace mpuface {
namespace {

using testing::enrolled_face;
using testing::temp_dir;

// Subjects 1..3 of the built-in model (seed 5, frontal1), enrolled into a new gallery.
GalleryStore three_faces(const std::string& tag) {
  GalleryStore store = GalleryStore::open(temp_dir(tag) / "g.db", true);
  for (int s = 1; s <= 3; ++s) {
    const EnrollResult& r = enrolled_face(5, s, "frontal1");
    store.enroll("cara" + std::to_string(s), r.tmpl, r.registered, r.quality);
  }
  return store;
}

TEST(Cohort, MemberProbeIsTheUpperFaceCropResampled) {
  const EnrollResult& r = enrolled_face(5, 1, "frontal1");
  const Scan p = cohort_probe(r.registered, 2.0f);
  ASSERT_GT(p.points.size(), 300u);
  EXPECT_LT(p.points.size(), r.registered.points.size());
  ASSERT_EQ(p.normals.size(), p.points.size());
  for (const Eigen::Vector3f& q : p.points) EXPECT_TRUE(in_upper_face(q)) << q.transpose();
}

TEST(Cohort, StatisticsEqualThePairwiseMatchesWithoutGenuinePairs) {
  GalleryStore store = three_faces("cohort_oracle");
  CohortSettings settings;
  settings.matcher = "adaptive-cpu";
  settings.norm.min_members = 2;  // three subjects: two impostors a template
  const CohortBuild b = build_cohort(store, settings);
  EXPECT_EQ(b.members, 3u);
  EXPECT_EQ(b.templates, 3u);
  EXPECT_EQ(b.pairs, 6u);
  ASSERT_TRUE(b.scale.valid());

  // The oracle: every (member, template) pair of different subjects matched alone.
  const std::vector<GalleryStore::Loaded> loaded = store.load_templates();
  const std::vector<CohortMember> members = store.load_cohort();
  ASSERT_EQ(members.size(), 3u);
  std::unique_ptr<Matcher> m = make_matcher("adaptive-cpu");
  std::vector<GalleryItem> items;
  for (const GalleryStore::Loaded& l : loaded) items.push_back({&l.tmpl, nullptr});
  m->prepare(items);
  const auto norms = store.template_norms();
  ASSERT_EQ(norms.size(), 3u);
  std::vector<CohortStats> expected;
  for (std::size_t t = 0; t < loaded.size(); ++t) {
    std::vector<double> scores;
    for (const CohortMember& member : members) {
      if (member.subject == loaded[t].row.subject) continue;
      scores.push_back(
          m->match(member.probe, t, Eigen::Isometry3d::Identity(), settings.icp).score);
    }
    expected.push_back(cohort_stats(scores));
    EXPECT_EQ(norms[t].first, loaded[t].row.id);
    EXPECT_EQ(norms[t].second.members, 2u);
    EXPECT_NEAR(norms[t].second.mean, expected.back().mean, 1e-12);
    EXPECT_NEAR(norms[t].second.sd, expected.back().sd, 1e-12);
    // Impostors of different built-in identities score well below a genuine match.
    EXPECT_LT(norms[t].second.mean, 0.9);
  }
  const CohortScale scale = cohort_scale(expected);
  EXPECT_NEAR(b.scale.mean, scale.mean, 1e-12);
  EXPECT_NEAR(b.scale.sd, scale.sd, 1e-12);
  EXPECT_EQ(store.cohort_info().matcher, "adaptive-cpu");
  const LoadedGallery g = load_gallery(store, false);
  ASSERT_EQ(g.norms.size(), 3u);
  EXPECT_NEAR(g.norms[2].mean, expected[2].mean, 1e-12);
}

TEST(Cohort, OpenClStatisticsMatchTheCpuOracle) {
  GalleryStore cpu_store = three_faces("cohort_cpu");
  GalleryStore ocl_store = three_faces("cohort_ocl");
  CohortSettings settings;
  settings.norm.min_members = 2;
  settings.matcher = "adaptive-cpu";
  const CohortBuild cpu = build_cohort(cpu_store, settings);
  settings.matcher = "adaptive";
  const CohortBuild ocl = build_cohort(ocl_store, settings);
  EXPECT_EQ(ocl_store.cohort_info().matcher, "adaptive");
  const auto a = cpu_store.template_norms(), b = ocl_store.template_norms();
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_NEAR(a[i].second.mean, b[i].second.mean, 2e-3);
    EXPECT_NEAR(a[i].second.sd, b[i].second.sd, 2e-3);
  }
  EXPECT_NEAR(cpu.scale.mean, ocl.scale.mean, 2e-3);
}

TEST(Cohort, ALaterTemplateIsMeasuredAgainstTheStoredCohort) {
  GalleryStore store = three_faces("cohort_later");
  CohortSettings settings;
  settings.matcher = "adaptive-cpu";
  settings.norm.min_members = 2;
  (void)build_cohort(store, settings);
  const EnrollResult& newcomer = enrolled_face(5, 4, "frontal1");
  const std::optional<CohortStats> s =
      CohortScorer(store, {}, settings.icp).stats(newcomer.tmpl, "cara4");
  ASSERT_TRUE(s.has_value());
  EXPECT_EQ(s->members, 3u);  // cara4 is no member: every member is an impostor
  std::unique_ptr<Matcher> m = make_matcher("adaptive-cpu");
  m->prepare({{&newcomer.tmpl, nullptr}});
  std::vector<double> scores;
  for (const CohortMember& member : store.load_cohort()) {
    scores.push_back(m->match(member.probe, 0, Eigen::Isometry3d::Identity(), settings.icp).score);
  }
  EXPECT_NEAR(s->mean, cohort_stats(scores).mean, 1e-12);
  store.clear_cohort();
  const CohortScorer none(store, {}, settings.icp);
  EXPECT_FALSE(none.active());
  EXPECT_FALSE(none.stats(newcomer.tmpl, "cara4"));
}

TEST(Cohort, BatchEnrollmentStoresTheStatisticsOfEachNewTemplate) {
  GalleryStore store = three_faces("cohort_batch");
  CohortSettings settings;
  settings.matcher = "adaptive-cpu";
  (void)build_cohort(store, settings);
  const synth::FaceModel model = synth::subdivide(synth::builtin_face_model());
  const std::filesystem::path file = store.path().parent_path() / "cara4_frontal1.ply";
  write_scan(synth::capture_scan(model, synth::make_preset("gavabdb"), 5, 4, "frontal1").scan,
             file);
  const EnrollBatchReport r = enroll_batch(store, {{"cara4", file.string()}}, EnrollSettings{});
  ASSERT_EQ(r.enrolled.size(), 1u);
  const auto norms = store.template_norms();
  ASSERT_EQ(norms.size(), 4u);
  EXPECT_EQ(norms.back().first, r.enrolled.front().id);
  EXPECT_EQ(norms.back().second.members, 3u);
}

TEST(Cohort, OneSubjectGivesNoCohort) {
  GalleryStore store = GalleryStore::open(temp_dir("cohort_one") / "g.db", true);
  const EnrollResult& r = enrolled_face(5, 1, "frontal1");
  store.enroll("cara1", r.tmpl, r.registered, r.quality);
  const CohortBuild b = build_cohort(store, {});
  EXPECT_EQ(b.members, 0u);
  EXPECT_EQ(store.cohort_info().members, 0u);
  EXPECT_TRUE(load_gallery(store, false).norms.empty());
}

}  // namespace
}  // namespace mpuface
