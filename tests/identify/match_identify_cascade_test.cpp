// The two-stage 1:N cascade of identify() (IdentifySettings::rerank): a sparse screening batch
// over every item, then one batch refining the best `rerank` items (from the identity, or from
// their screening poses when asked),
// ranked ahead of the screened-only rest. Checked against a scripted matcher that records what
// each batch asked for.
#include <gtest/gtest.h>

#include "identify/identify.hpp"

namespace mpuface {
namespace {

// score = scores[item] (+ 0.001 in the refining batch, to tell the stages apart); the pose it
// returns is a translation by the item index, so the refining batch's initial poses show
// which screening result they came from.
class StagedMatcher final : public Matcher {
 public:
  explicit StagedMatcher(std::vector<double> scores) : scores_(std::move(scores)) {}
  std::string name() const override { return "staged"; }
  void prepare(const std::vector<GalleryItem>&) override {}
  MatchResult match(const Scan& probe, std::size_t item, const Eigen::Isometry3d& initial,
                    const IcpSettings&) const override {
    MatchResult r;
    const bool refining = probe.points.size() > 100;
    r.score = scores_.at(item) + (refining ? 0.001 : 0.0);
    r.pose = Eigen::Isometry3d::Identity();
    r.pose.translation() = Eigen::Vector3d(static_cast<double>(item), 0, 0);
    r.inliers = probe.points.size();
    if (refining && expect_screening_pose) {
      EXPECT_EQ(initial.translation().x(), static_cast<double>(item));
    }
    return r;
  }
  std::vector<MatchResult> match_batch(const std::vector<const Scan*>& probes,
                                       const std::vector<MatchPair>& pairs,
                                       const IcpSettings& s) const override {
    std::vector<std::size_t> sizes;
    for (const MatchPair& p : pairs) sizes.push_back(probes[p.probe]->points.size());
    batch_sizes.push_back(sizes);
    batch_items.emplace_back();
    batch_initial.emplace_back();
    for (const MatchPair& p : pairs) {
      batch_items.back().push_back(p.item);
      batch_initial.back().push_back(p.initial);
    }
    iterations.push_back(s.max_iterations);
    return Matcher::match_batch(probes, pairs, s);
  }
  mutable std::vector<std::vector<std::size_t>> batch_sizes, batch_items;
  mutable std::vector<int> iterations;
  mutable std::vector<std::vector<Eigen::Isometry3d>> batch_initial;
  bool expect_screening_pose = true;  // refining batches start from the screening poses

 private:
  std::vector<double> scores_;
};

LoadedGallery gallery(std::size_t n) {
  LoadedGallery g;
  g.name = "cascade.db";
  for (std::size_t i = 0; i < n; ++i) {
    g.templates.emplace_back();
    g.subjects.push_back("s" + std::to_string(i));
    g.template_ids.push_back(static_cast<std::int64_t>(i + 1));
  }
  return g;
}

Scan probe(std::size_t points) {
  Scan p;
  for (std::size_t i = 0; i < points; ++i) {
    p.points.emplace_back(static_cast<float>(i), 0.0f, 0.0f);
    p.normals.emplace_back(0.0f, 0.0f, 1.0f);
  }
  return p;
}

TEST(MatchIdentifyCascade, ScreensEveryItemSparselyThenRefinesTheBest) {
  const LoadedGallery g = gallery(6);
  StagedMatcher m({0.1, 0.7, 0.3, 0.9, 0.2, 0.8});
  IdentifySettings s;
  s.rerank = 2;
  s.screen_points = 50;
  s.screen_iterations = 7;
  s.top_k = 0;
  s.refine_from_screening_pose = true;
  const Scan p = probe(1000);
  const std::vector<Candidate> cs = identify(m, g, p, s);
  ASSERT_EQ(m.batch_sizes.size(), 2u);
  // Screening: all 6 items, every 20th point (50 of 1000), 7 iterations at most.
  EXPECT_EQ(m.batch_items[0], (std::vector<std::size_t>{0, 1, 2, 3, 4, 5}));
  for (const std::size_t n : m.batch_sizes[0]) EXPECT_EQ(n, 50u);
  EXPECT_EQ(m.iterations[0], 7);
  // Refining: the two best screening scores (items 3, 5), the full probe, the full settings.
  EXPECT_EQ(m.batch_items[1], (std::vector<std::size_t>{3, 5}));
  for (const std::size_t n : m.batch_sizes[1]) EXPECT_EQ(n, 1000u);
  EXPECT_EQ(m.iterations[1], IcpSettings{}.max_iterations);
  // Ranked: refined first (their refined results), then the screened-only rest by score.
  ASSERT_EQ(cs.size(), 6u);
  const std::vector<std::size_t> order{3, 5, 1, 2, 4, 0};
  for (std::size_t k = 0; k < cs.size(); ++k) {
    EXPECT_EQ(cs[k].item, order[k]);
    EXPECT_EQ(cs[k].rank, k + 1);
    EXPECT_EQ(cs[k].refined, k < 2);
    EXPECT_EQ(cs[k].result.inliers, k < 2 ? 1000u : 50u);
  }
  EXPECT_DOUBLE_EQ(cs[0].result.score, 0.901);
}

TEST(MatchIdentifyCascade, RefinesFromTheIdentityByDefault) {
  const LoadedGallery g = gallery(5);
  StagedMatcher m({0.5, 0.4, 0.3, 0.2, 0.1});
  m.expect_screening_pose = false;
  IdentifySettings s;
  s.rerank = 2;
  s.screen_points = 50;
  const Scan p = probe(1000);
  const std::vector<Candidate> cs = identify(m, g, p, s);
  ASSERT_EQ(m.batch_items.size(), 2u);
  EXPECT_EQ(m.batch_items[1], (std::vector<std::size_t>{0, 1}));
  for (const Eigen::Isometry3d& initial : m.batch_initial[1]) {
    EXPECT_TRUE(initial.isApprox(Eigen::Isometry3d::Identity()));
  }
  for (const Eigen::Isometry3d& initial : m.batch_initial[0]) {
    EXPECT_TRUE(initial.isApprox(Eigen::Isometry3d::Identity()));
  }
  EXPECT_TRUE(cs[0].refined);
}

TEST(MatchIdentifyCascade, OffForSmallGalleriesAndWhenRerankIsZero) {
  const LoadedGallery g = gallery(4);
  const Scan p = probe(1000);
  for (const std::size_t rerank : {std::size_t{0}, std::size_t{4}, std::size_t{32}}) {
    StagedMatcher m({0.1, 0.7, 0.3, 0.9});
    m.expect_screening_pose = false;  // no cascade: every pair starts from the identity
    IdentifySettings s;
    s.rerank = rerank;
    const std::vector<Candidate> cs = identify(m, g, p, s);
    ASSERT_EQ(m.batch_sizes.size(), 1u) << rerank;  // one full batch over every item
    EXPECT_EQ(m.batch_items[0].size(), 4u);
    ASSERT_EQ(cs.size(), 4u);
    for (const Candidate& c : cs) EXPECT_TRUE(c.refined);
    EXPECT_EQ(cs[0].item, 3u);
  }
}

TEST(MatchIdentifyCascade, ManyProbesKeepTheirOwnShortlists) {
  const LoadedGallery g = gallery(5);
  StagedMatcher m({0.5, 0.4, 0.3, 0.2, 0.1});
  IdentifySettings s;
  s.rerank = 1;
  s.top_k = 2;
  s.screen_points = 50;
  s.refine_from_screening_pose = true;
  const Scan a = probe(800), b = probe(900);
  const auto out = identify_batch(m, g, {&a, &b}, s);
  ASSERT_EQ(out.size(), 2u);
  ASSERT_EQ(m.batch_items.size(), 2u);
  EXPECT_EQ(m.batch_items[0].size(), 10u);                        // 2 probes x 5 items
  EXPECT_EQ(m.batch_items[1], (std::vector<std::size_t>{0, 0}));  // each probe's best
  for (const auto& cs : out) {
    ASSERT_EQ(cs.size(), 2u);
    EXPECT_EQ(cs[0].item, 0u);
    EXPECT_TRUE(cs[0].refined);
    EXPECT_EQ(cs[1].item, 1u);
    EXPECT_FALSE(cs[1].refined);
  }
  EXPECT_EQ(out[0][0].result.inliers, 800u);
  EXPECT_EQ(out[1][0].result.inliers, 900u);
}

}  // namespace
}  // namespace mpuface
