// Score normalisation (host/identify/score_norm.hpp): the statistics and the blend against values
// worked out by hand, the rules that leave a score raw, and identification ranking by the
// normalised score (a hub template that beats the mate on raw scores loses on normalised ones).
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "identify/identify.hpp"
#include "identify/score_norm.hpp"

namespace mpuface {
namespace {

TEST(ScoreNorm, StatisticsAreMeanAndPopulationSdOfTheFiniteScores) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const CohortStats s = cohort_stats({0.2, 0.4, nan, 0.6, 0.8});
  EXPECT_EQ(s.members, 4u);
  EXPECT_NEAR(s.mean, 0.5, 1e-12);
  EXPECT_NEAR(s.sd, std::sqrt(0.05), 1e-12);  // ((0.09 + 0.01) * 2) / 4
  const CohortStats none = cohort_stats({nan});
  EXPECT_EQ(none.members, 0u);
  EXPECT_EQ(none.sd, 0.0);
}

TEST(ScoreNorm, ScaleIsTheMedianOfTemplatesWithASpread) {
  const std::vector<CohortStats> t = {{0.30, 0.10, 3}, {0.20, 0.05, 5}, {0.40, 0.20, 4},
                                      {0.90, 0.00, 7}, {0.80, 0.50, 1}, {0.25, 0.07, 9}};
  const CohortScale scale = cohort_scale(t);  // no spread, or one member: left out
  EXPECT_NEAR(scale.mean, 0.275, 1e-12);      // median of 0.20, 0.25, 0.30, 0.40
  EXPECT_NEAR(scale.sd, 0.085, 1e-12);        // median of 0.05, 0.07, 0.10, 0.20
  EXPECT_FALSE(cohort_scale({{0.3, 0.1, 1}}).valid());
}

TEST(ScoreNorm, BlendMatchesTheFormula) {
  const CohortScale scale{0.30, 0.10};
  ScoreNormSettings s;  // weight 0.33, min_members 30
  const CohortStats hub{0.45, 0.05, 60};
  // z = 0.30 + 0.10 * (0.60 - 0.45) / 0.05 = 0.60; n = 0.67 * 0.60 + 0.33 * 0.60
  EXPECT_NEAR(normalise_score(0.60, hub, scale, s), 0.60, 1e-12);
  // z = 0.30 + 0.10 * (0.50 - 0.45) / 0.05 = 0.40; n = 0.67 * 0.50 + 0.33 * 0.40 = 0.467
  EXPECT_NEAR(normalise_score(0.50, hub, scale, s), 0.467, 1e-12);
  // A typical template keeps its score.
  EXPECT_NEAR(normalise_score(0.5, {0.30, 0.10, 60}, scale, s), 0.5, 1e-12);
  // Weight 1: the Z-score on the cohort's scale.
  s.weight = 1.0;
  EXPECT_NEAR(normalise_score(0.50, hub, scale, s), 0.40, 1e-12);
  // Weight 0: the raw score.
  s.weight = 0.0;
  EXPECT_NEAR(normalise_score(0.50, hub, scale, s), 0.50, 1e-12);
}

TEST(ScoreNorm, RawWhereStatisticsCannotNormalise) {
  const CohortScale scale{0.30, 0.10};
  ScoreNormSettings s;
  EXPECT_EQ(normalise_score(0.5, {0.45, 0.05, 29}, scale, s), 0.5);  // too few members
  EXPECT_EQ(normalise_score(0.5, {}, scale, s), 0.5);                // none at all
  EXPECT_EQ(normalise_score(0.5, {0.45, 0.05, 60}, CohortScale{}, s), 0.5);
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(normalise_score(-inf, {0.45, 0.05, 60}, scale, s), -inf);
  EXPECT_TRUE(std::isnan(
      normalise_score(std::numeric_limits<double>::quiet_NaN(), {0.45, 0.05, 60}, scale, s)));
  s.enabled = false;
  EXPECT_EQ(normalise_score(0.5, {0.45, 0.05, 60}, scale, s), 0.5);
}

TEST(ScoreNorm, TinySdIsRaisedToAFractionOfTheCohorts) {
  const CohortScale scale{0.30, 0.10};
  ScoreNormSettings s;
  s.weight = 1.0;
  // sd 0.001 -> 0.025 (a quarter of 0.10): z = 0.30 + 0.10 * 0.05 / 0.025 = 0.50
  EXPECT_NEAR(normalise_score(0.35, {0.30, 0.001, 60}, scale, s), 0.50, 1e-12);
}

TEST(ScoreNorm, FamiliesOfMatchers) {
  EXPECT_TRUE(norms_apply("adaptive", "adaptive"));
  EXPECT_TRUE(norms_apply("adaptive-cpu", "adaptive"));
  EXPECT_TRUE(norms_apply("adaptive", "adaptive-cpu"));
  EXPECT_FALSE(norms_apply("kdtree", "adaptive"));
  EXPECT_FALSE(norms_apply("adaptive", ""));
}

// Returns scores[item] for every probe.
class FixedScores final : public Matcher {
 public:
  explicit FixedScores(std::vector<double> scores) : scores_(std::move(scores)) {}
  std::string name() const override { return "fixed"; }
  void prepare(const std::vector<GalleryItem>&) override {}
  MatchResult match(const Scan&, std::size_t item, const Eigen::Isometry3d&,
                    const IcpSettings&) const override {
    MatchResult r;
    r.score = scores_.at(item);
    return r;
  }

 private:
  std::vector<double> scores_;
};

LoadedGallery three_subjects() {
  LoadedGallery g;
  g.name = "norm.db";
  g.subjects = {"hub", "mate", "other"};
  g.template_ids = {1, 2, 3};
  g.templates.resize(3);
  return g;
}

TEST(ScoreNorm, IdentifyRanksByTheNormalisedScore) {
  const FixedScores m({0.52, 0.50, 0.30});
  LoadedGallery g = three_subjects();
  Scan probe;
  probe.points = {Eigen::Vector3f::Zero()};
  // Without statistics the hub wins on its raw score.
  std::vector<Candidate> raw = identify(m, g, probe);
  ASSERT_EQ(raw.size(), 3u);
  EXPECT_EQ(raw[0].subject, "hub");
  EXPECT_EQ(raw[0].normalised_score, raw[0].result.score);
  // The hub scores 0.45 against impostors on average, the mate 0.25: normalised, the mate wins.
  g.norms = {{0.45, 0.05, 60}, {0.25, 0.05, 60}, {0.30, 0.10, 60}};
  g.norm_scale = {0.30, 0.08};
  g.norm_matcher = "fixed";
  std::vector<Candidate> norm = identify(m, g, probe);
  ASSERT_EQ(norm.size(), 3u);
  EXPECT_EQ(norm[0].subject, "mate");
  EXPECT_EQ(norm[0].result.score, 0.50);  // the raw score stays as it was
  EXPECT_NEAR(norm[0].normalised_score,
              normalise_score(0.50, g.norms[1], g.norm_scale, ScoreNormSettings{}), 1e-15);
  EXPECT_GT(norm[0].normalised_score, norm[1].normalised_score);
  // Statistics of another matcher's scores, or normalisation off: raw ranking again.
  g.norm_matcher = "kdtree";
  EXPECT_EQ(identify(m, g, probe)[0].subject, "hub");
  g.norm_matcher = "fixed";
  IdentifySettings off;
  off.norm.enabled = false;
  EXPECT_EQ(identify(m, g, probe, off)[0].subject, "hub");
}

TEST(ScoreNorm, VerifyDecidesOnTheRawScoreAndReportsTheNormalisedOne) {
  const FixedScores m({0.52, 0.50, 0.30});
  LoadedGallery g = three_subjects();
  g.norms = {{0.45, 0.05, 60}, {0.25, 0.05, 60}, {0.30, 0.10, 60}};
  g.norm_scale = {0.30, 0.08};
  g.norm_matcher = "fixed";
  Scan probe;
  probe.points = {Eigen::Vector3f::Zero()};
  const Verification v = verify(m, g, probe, "hub", 0.51);
  EXPECT_TRUE(v.accepted);  // 0.52 >= 0.51, although normalised it is lower
  EXPECT_LT(v.best.normalised_score, 0.51);
}

}  // namespace
}  // namespace mpuface
