// Identification and verification (host/identify/identify.hpp): ranking, ties, per-subject best,
// top-k, empty gallery, unknown subject and threshold against a scripted matcher, then end to end
// with built-in-face templates enrolled into a temporary SQLite gallery and "adaptive-cpu".
#include <cmath>
#include <limits>
#include <set>

#include <gtest/gtest.h>

#include "enroll/enroll.hpp"
#include "face/probe.hpp"
#include "identify/identify.hpp"
#include "match/matchers.hpp"
#include "store/gallery_load.hpp"
#include "synth/capture.hpp"
#include "test_util.hpp"

namespace mpuface {
namespace {

using testing::expect_error;

// Returns scores[item] (and inliers = item + 1, to tell results apart); records every batch.
class ScriptedMatcher final : public Matcher {
 public:
  explicit ScriptedMatcher(std::vector<double> scores) : scores_(std::move(scores)) {}
  std::string name() const override { return "scripted"; }
  void prepare(const std::vector<GalleryItem>& gallery) override { prepared_ = gallery.size(); }
  MatchResult match(const Scan& probe, std::size_t item, const Eigen::Isometry3d& initial,
                    const IcpSettings&) const override {
    EXPECT_LT(item, prepared_);
    EXPECT_TRUE(initial.isApprox(Eigen::Isometry3d::Identity()));
    MatchResult r;
    // A probe's first x coordinate shifts every score, so that probes give different rankings.
    const double shift = probe.empty() ? 0.0 : probe.points.front().x();
    r.score = scores_.at(item) + shift;
    r.inliers = item + 1;
    return r;
  }
  std::vector<MatchResult> match_batch(const std::vector<const Scan*>& probes,
                                       const std::vector<MatchPair>& pairs,
                                       const IcpSettings& s) const override {
    batches.push_back(pairs);
    return Matcher::match_batch(probes, pairs, s);
  }
  mutable std::vector<std::vector<MatchPair>> batches;

 private:
  std::vector<double> scores_;
  std::size_t prepared_ = 0;
};

// A gallery of `subjects.size()` items without grids (the scripted matcher never reads them).
LoadedGallery fake_gallery(const std::vector<std::string>& subjects) {
  LoadedGallery g;
  g.name = "fake.db";
  g.subjects = subjects;
  for (std::size_t i = 0; i < subjects.size(); ++i) {
    g.templates.emplace_back();
    g.template_ids.push_back(static_cast<std::int64_t>(100 + i));
  }
  return g;
}

const Scan& probe() {
  static const Scan s = [] {
    Scan p;
    p.points = {Eigen::Vector3f::Zero()};
    return p;
  }();
  return s;
}

std::vector<std::size_t> items_of(const std::vector<Candidate>& cs) {
  std::vector<std::size_t> v;
  for (const Candidate& c : cs) v.push_back(c.item);
  return v;
}

TEST(MatchIdentify, RanksByScoreInOneBatch) {
  const LoadedGallery g = fake_gallery({"a", "b", "c"});
  ScriptedMatcher m({0.2, 0.9, 0.5});
  m.prepare(g.items());
  const std::vector<Candidate> cs = identify(m, g, probe());
  EXPECT_EQ(items_of(cs), (std::vector<std::size_t>{1, 2, 0}));
  for (std::size_t i = 0; i < cs.size(); ++i) EXPECT_EQ(cs[i].rank, i + 1);
  EXPECT_EQ(cs[0].subject, "b");
  EXPECT_EQ(cs[0].template_id, 101);
  EXPECT_EQ(cs[0].result.score, 0.9);
  EXPECT_EQ(cs[0].result.inliers, 2u);  // the result of item 1 travelled with it
  ASSERT_EQ(m.batches.size(), 1u);      // one batch over every item
  ASSERT_EQ(m.batches[0].size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(m.batches[0][i].probe, 0u);
    EXPECT_EQ(m.batches[0][i].item, i);
  }
}

TEST(MatchIdentify, TiesGoToTheLowerItemAndNanRanksLast) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const LoadedGallery g = fake_gallery({"a", "b", "c", "d", "e"});
  ScriptedMatcher m({0.5, 0.7, nan, 0.5, 0.7});
  m.prepare(g.items());
  EXPECT_EQ(items_of(identify(m, g, probe())), (std::vector<std::size_t>{1, 4, 0, 3, 2}));
}

TEST(MatchIdentify, PerSubjectKeepsEachSubjectsBestTemplate) {
  const LoadedGallery g = fake_gallery({"a", "a", "b", "b", "c"});
  ScriptedMatcher m({0.3, 0.8, 0.9, 0.1, 0.2});
  m.prepare(g.items());
  IdentifySettings s;
  const std::vector<Candidate> best = identify(m, g, probe(), s);
  EXPECT_EQ(items_of(best), (std::vector<std::size_t>{2, 1, 4}));
  EXPECT_EQ(best[1].subject, "a");
  EXPECT_EQ(best[1].rank, 2u);
  s.per_subject = false;
  EXPECT_EQ(items_of(identify(m, g, probe(), s)), (std::vector<std::size_t>{2, 1, 0, 4, 3}));
}

TEST(MatchIdentify, TopKCutsAfterThePerSubjectMerge) {
  const LoadedGallery g = fake_gallery({"a", "a", "b", "c", "d"});
  ScriptedMatcher m({0.9, 0.8, 0.7, 0.6, 0.5});
  m.prepare(g.items());
  IdentifySettings s;
  s.top_k = 2;
  EXPECT_EQ(items_of(identify(m, g, probe(), s)), (std::vector<std::size_t>{0, 2}));
  s.top_k = 0;  // all
  EXPECT_EQ(identify(m, g, probe(), s).size(), 4u);
  s.top_k = 99;
  EXPECT_EQ(identify(m, g, probe(), s).size(), 4u);
  s.top_k = 1;
  s.per_subject = false;
  const std::vector<Candidate> one = identify(m, g, probe(), s);
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(one[0].rank, 1u);
}

TEST(MatchIdentify, EmptyGalleryGivesNoCandidates) {
  const LoadedGallery g = fake_gallery({});
  ScriptedMatcher m({});
  m.prepare(g.items());
  EXPECT_TRUE(identify(m, g, probe()).empty());
  EXPECT_TRUE(m.batches.empty());  // nothing to launch
  EXPECT_TRUE(identify_batch(m, g, {&probe(), &probe()}).at(1).empty());
  expect_error([&] { verify(m, g, probe(), "a", 0.5); }, ErrorKind::kUsage, "no subject 'a'");
}

TEST(MatchIdentify, BatchOfProbesIsOneBatchAndMatchesSingleCalls) {
  const LoadedGallery g = fake_gallery({"a", "b", "c"});
  ScriptedMatcher m({0.2, 0.9, 0.5});
  m.prepare(g.items());
  Scan second = probe();
  second.points.front().x() = 0.25f;  // shifts scores, ranking unchanged but values differ
  const auto all = identify_batch(m, g, {&probe(), &second});
  ASSERT_EQ(m.batches.size(), 1u);
  ASSERT_EQ(m.batches[0].size(), 6u);
  EXPECT_EQ(m.batches[0][4].probe, 1u);
  EXPECT_EQ(m.batches[0][4].item, 1u);
  ASSERT_EQ(all.size(), 2u);
  const std::vector<Candidate> one = identify(m, g, second);
  ASSERT_EQ(all[1].size(), one.size());
  for (std::size_t i = 0; i < one.size(); ++i) {
    EXPECT_EQ(all[1][i].item, one[i].item);
    EXPECT_EQ(all[1][i].result.score, one[i].result.score);
  }
  EXPECT_DOUBLE_EQ(all[1][0].result.score, 1.15);
  EXPECT_EQ(all[0][0].result.score, 0.9);
}

TEST(MatchIdentify, VerifyMatchesOnlyTheSubjectAndAppliesTheThreshold) {
  const LoadedGallery g = fake_gallery({"a", "b", "a", "c"});
  ScriptedMatcher m({0.4, 0.95, 0.6, 0.99});
  m.prepare(g.items());
  const Verification v = verify(m, g, probe(), "a", 0.6);
  ASSERT_EQ(m.batches.size(), 1u);
  ASSERT_EQ(m.batches[0].size(), 2u);  // items 0 and 2 only
  EXPECT_EQ(m.batches[0][0].item, 0u);
  EXPECT_EQ(m.batches[0][1].item, 2u);
  EXPECT_TRUE(v.accepted);  // 0.6 >= 0.6
  EXPECT_EQ(v.subject, "a");
  EXPECT_EQ(v.threshold, 0.6);
  EXPECT_EQ(v.best.item, 2u);
  EXPECT_EQ(v.best.template_id, 102);
  EXPECT_EQ(v.best.result.score, 0.6);
  EXPECT_FALSE(verify(m, g, probe(), "a", 0.61).accepted);
  EXPECT_TRUE(verify(m, g, probe(), "c", 0.61).accepted);
  expect_error([&] { verify(m, g, probe(), "zed", 0.5); }, ErrorKind::kUsage,
               "fake.db: no subject 'zed' (3 subjects");
}

TEST(MatchIdentify, ItemsPointIntoTheGallery) {
  LoadedGallery g = fake_gallery({"a", "b"});
  std::vector<GalleryItem> items = g.items();
  ASSERT_EQ(items.size(), 2u);
  EXPECT_EQ(items[1].tmpl, &g.templates[1]);
  EXPECT_EQ(items[1].scan, nullptr);
  g.scans.resize(2);
  items = g.items();
  EXPECT_EQ(items[0].scan, &g.scans[0]);
  EXPECT_FALSE(matcher_needs_scans("adaptive"));
  EXPECT_FALSE(matcher_needs_scans("adaptive-cpu"));
  EXPECT_TRUE(matcher_needs_scans("kdtree"));
  EXPECT_TRUE(matcher_needs_scans("embree-ray"));
}

// End to end: frontal1 captures of 3 built-in-face subjects enrolled into SQLite, loaded back,
// and each subject's frontal2 (another capture: new scanner noise and a slightly different pose)
// prepared as a probe identifies its own subject first with the adaptive-cpu matcher.
TEST(MatchIdentify, SecondCaptureIdentifiesItsSubjectFromSqlite) {
  const synth::FaceModel model = synth::subdivide(synth::builtin_face_model());
  const synth::Preset preset = synth::make_preset("gavabdb");
  constexpr std::uint64_t kSeed = 9;
  constexpr int kSubjects = 3;
  const std::filesystem::path db = testing::temp_dir("") / "g.db";
  {
    GalleryStore store = GalleryStore::open(db, true);
    for (int s = 1; s <= kSubjects; ++s) {
      const Scan raw = synth::capture_scan(model, preset, kSeed, s, "frontal1").scan;
      const EnrollResult e = build_template(raw, "frontal1.ply", 0);
      store.enroll("cara" + std::to_string(s), e.tmpl, e.registered);
    }
  }
  const GalleryStore store = GalleryStore::open(db, false);
  const LoadedGallery g = load_gallery(store, false);
  ASSERT_EQ(g.size(), 3u);
  EXPECT_TRUE(g.scans.empty());
  EXPECT_EQ(g.subjects, (std::vector<std::string>{"cara1", "cara2", "cara3"}));
  EXPECT_LT(g.template_ids[0], g.template_ids[1]);
  EXPECT_EQ(g.name, db.string());
  const LoadedGallery with_scans = load_gallery(store, true);
  ASSERT_EQ(with_scans.scans.size(), 3u);
  EXPECT_GT(with_scans.scans[2].points.size(), 1000u);

  const std::unique_ptr<Matcher> m = make_matcher("adaptive-cpu");
  m->prepare(g.items());
  for (int s = 1; s <= kSubjects; ++s) {
    const Scan raw = synth::capture_scan(model, preset, kSeed, s, "frontal2").scan;
    const PreparedProbe p = prepare_probe(raw, "frontal2.ply");
    const std::vector<Candidate> cs = identify(*m, g, p.scan);
    ASSERT_EQ(cs.size(), 3u);
    for (const Candidate& c : cs) {
      std::printf("probe cara%d: rank %zu %s score %.4f mse %.4f inliers %.3f it %d\n", s, c.rank,
                  c.subject.c_str(), c.result.score, c.result.mse_mm2, c.result.inlier_fraction,
                  c.result.iterations);
    }
    EXPECT_EQ(cs[0].subject, "cara" + std::to_string(s));
    EXPECT_GT(cs[0].result.score, cs[1].result.score);
    // The cascade (screen all with ~400 points, refine the best one) finds the same subject, and
    // its refined match is the full match of that template (both from the identity).
    IdentifySettings cascade;
    cascade.rerank = 1;
    const std::vector<Candidate> cc = identify(*m, g, p.scan, cascade);
    ASSERT_EQ(cc.size(), 3u);
    EXPECT_EQ(cc[0].subject, cs[0].subject);
    EXPECT_TRUE(cc[0].refined);
    EXPECT_FALSE(cc[1].refined);
    EXPECT_EQ(cc[0].result.score, cs[0].result.score);
    const Verification v = verify(*m, g, p.scan, cs[0].subject, kDefaultVerifyThreshold);
    EXPECT_EQ(v.best.result.score, cs[0].result.score);  // the same pair, the same result
    EXPECT_TRUE(v.accepted) << v.best.result.score;
  }
}

}  // namespace
}  // namespace mpuface
