// Open-set identification (eval/open_set.hpp) against a brute-force oracle: every candidate
// threshold tried, the lowest one with FPIR <= target kept, FNIR counted at it; random searches
// with ties and failures (NaN), fixed seeds, across sizes. And the choice of the subjects left
// out of the gallery (non_mated_subjects).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <set>

#include "eval/eval.hpp"
#include "eval/open_set.hpp"
#include "mpuface/error.hpp"

namespace mpuface::eval {
namespace {

constexpr double kNoScore = std::numeric_limits<double>::quiet_NaN();

struct Searches {
  std::vector<ProbeRank> ranks;
  std::vector<std::size_t> mated, non_mated;
};

// Scores on a coarse grid (ties), a failure now and then (NaN: no candidates).
Searches random_searches(std::mt19937& rng, std::size_t mated, std::size_t non_mated) {
  std::uniform_int_distribution<int> grid(0, 40), rank(1, 4), fail(0, 19);
  Searches s;
  for (std::size_t i = 0; i < mated + non_mated; ++i) {
    ProbeRank r;
    const bool failed = fail(rng) == 0;
    if (i < mated) {
      r.genuine = failed ? kNoScore : grid(rng) / 40.0;
      r.rank = failed ? 0 : static_cast<std::size_t>(rank(rng));
      r.best_impostor = failed ? kNoScore : grid(rng) / 40.0;
      s.mated.push_back(i);
    } else {
      r.genuine = kNoScore;
      r.best_impostor = failed ? kNoScore : grid(rng) / 40.0;
      s.non_mated.push_back(i);
    }
    s.ranks.push_back(r);
  }
  return s;
}

// The oracle: FPIR and FNIR at a threshold, counted one search at a time.
double fpir_at(const Searches& s, double t) {
  std::size_t k = 0;
  for (const std::size_t r : s.non_mated) k += s.ranks[r].best_impostor >= t ? 1 : 0;
  return s.non_mated.empty() ? 0.0 : double(k) / double(s.non_mated.size());
}

double fnir_at(const Searches& s, double t) {
  std::size_t k = 0;
  for (const std::size_t r : s.mated) k += s.ranks[r].rank == 1 && s.ranks[r].genuine >= t ? 1 : 0;
  // No mated search: FNIR 1, as rank-1 is 0 without probes (metrics.hpp's identification).
  return s.mated.empty() ? 1.0 : 1.0 - double(k) / double(s.mated.size());
}

TEST(EvalOpenSet, ThresholdsAndRatesMatchTheBruteForceOracle) {
  std::mt19937 rng(8271);
  for (const std::size_t mated : {0u, 1u, 7u, 60u}) {
    for (const std::size_t non_mated : {0u, 1u, 9u, 150u, 700u}) {
      const Searches s = random_searches(rng, mated, non_mated);
      const OpenSet o = open_set(s.ranks, s.mated, s.non_mated, {0.01, 0.001, 0.2});
      ASSERT_EQ(o.points.size(), 3u);
      EXPECT_EQ(o.mated, mated);
      EXPECT_EQ(o.non_mated, non_mated);
      // Candidate thresholds: -inf and just above every score a search can have.
      std::set<double> candidates{-std::numeric_limits<double>::infinity()};
      for (int g = 0; g <= 40; ++g) {
        candidates.insert(std::nextafter(g / 40.0, std::numeric_limits<double>::infinity()));
      }
      for (const OpenSetPoint& p : o.points) {
        double want = std::numeric_limits<double>::infinity();
        for (const double t : candidates) {
          if (fpir_at(s, t) <= p.target_fpir + 1e-12) {
            want = t;
            break;
          }
        }
        EXPECT_EQ(p.threshold, want)
            << mated << " mated, " << non_mated << " non-mated, target " << p.target_fpir;
        EXPECT_DOUBLE_EQ(p.fpir, fpir_at(s, p.threshold));
        EXPECT_LE(p.fpir, p.target_fpir + 1e-12);
        EXPECT_DOUBLE_EQ(p.fnir, fnir_at(s, p.threshold));
        EXPECT_LE(p.fnir_ci.lo, p.fnir + 1e-12);
        EXPECT_GE(p.fnir_ci.hi, p.fnir - 1e-12);
        EXPECT_EQ(p.resolved, double(non_mated) * p.target_fpir >= 3.0);
      }
      std::size_t r1 = 0, r10 = 0;
      for (const std::size_t r : s.mated) {
        r1 += s.ranks[r].rank == 1;
        r10 += s.ranks[r].rank >= 1 && s.ranks[r].rank <= 10;
      }
      if (mated > 0) {
        EXPECT_DOUBLE_EQ(o.fnir_rank1, 1.0 - double(r1) / double(mated));
        EXPECT_DOUBLE_EQ(o.fnir_rank10, 1.0 - double(r10) / double(mated));
      }
    }
  }
}

// On the decision scores (ProbeRank::decision) the rates are those of the top scores with the
// decision score put in their place: for a non-mated search its top score, for a mated one its
// mate's score (the rank stays).
TEST(EvalOpenSet, DecisionScoresCountAsTopScoresInTheirPlace) {
  std::mt19937 rng(2011);
  std::uniform_int_distribution<int> grid(0, 80);
  for (const std::size_t non_mated : {0u, 9u, 150u}) {
    Searches s = random_searches(rng, 40, non_mated);
    Searches swapped = s;
    for (std::size_t i = 0; i < s.ranks.size(); ++i) {
      const bool failed = std::isnan(s.ranks[i].best_impostor);
      s.ranks[i].decision = failed ? kNoScore : grid(rng) / 40.0;
      double& top = i < 40 ? swapped.ranks[i].genuine : swapped.ranks[i].best_impostor;
      top = s.ranks[i].decision;
      if (i < 40 && s.ranks[i].rank == 0) top = kNoScore;
    }
    const std::vector<double> targets{0.2, 0.05, 0.01};
    const OpenSet got =
        open_set(s.ranks, s.mated, s.non_mated, targets, OpenSetScore::kProbeNormalised);
    const OpenSet want = open_set(swapped.ranks, swapped.mated, swapped.non_mated, targets);
    ASSERT_EQ(got.points.size(), want.points.size());
    for (std::size_t k = 0; k < got.points.size(); ++k) {
      EXPECT_EQ(got.points[k].threshold, want.points[k].threshold) << non_mated;
      EXPECT_EQ(got.points[k].fpir, want.points[k].fpir) << non_mated;
      EXPECT_EQ(got.points[k].fnir, want.points[k].fnir) << non_mated;
    }
    EXPECT_EQ(got.fnir_rank1, want.fnir_rank1);
  }
}

TEST(EvalOpenSet, NoNonMatedSearchAboveTheThresholdMeansAnyScoreFinds) {
  Searches s;
  s.ranks = {ProbeRank{1, 0.3, 0.1, "b"}, ProbeRank{2, 0.2, 0.4, "c"},
             ProbeRank{0, kNoScore, kNoScore, ""}};
  s.mated = {0, 1};
  s.non_mated = {2};  // failed: returns no candidate
  const OpenSet o = open_set(s.ranks, s.mated, s.non_mated, {0.01});
  EXPECT_EQ(o.points[0].threshold, -std::numeric_limits<double>::infinity());
  EXPECT_EQ(o.points[0].fpir, 0.0);
  EXPECT_DOUBLE_EQ(o.points[0].fnir, 0.5);  // the rank-2 mate is a miss at any threshold
  EXPECT_FALSE(o.points[0].resolved);
}

TEST(EvalOpenSet, BadRowsAndTargetsAreUsageErrors) {
  const std::vector<ProbeRank> ranks(3);
  EXPECT_THROW(open_set(ranks, {0, 3}, {}), Error);
  EXPECT_THROW(open_set(ranks, {0}, {5}), Error);
  EXPECT_THROW(open_set(ranks, {0}, {1}, {0.0}), Error);
  EXPECT_THROW(open_set(ranks, {0}, {1}, {1.0}), Error);
}

TEST(EvalOpenSet, LeftOutSubjectsAreEvenlySpreadAndCounted) {
  std::vector<std::string> subjects;
  for (int i = 1; i <= 61; ++i) subjects.push_back("cara" + std::to_string(i));
  for (const std::size_t count : {1u, 10u, 20u, 30u, 60u}) {
    const std::vector<std::string> out = non_mated_subjects(subjects, count);
    ASSERT_EQ(out.size(), count);
    EXPECT_EQ(std::set<std::string>(out.begin(), out.end()).size(), count);
    // Evenly spread: every block of 61 / count subjects holds about one.
    std::size_t first_half = 0;
    for (const std::string& s : out) first_half += std::stoi(s.substr(4)) <= 30 ? 1 : 0;
    EXPECT_NEAR(double(first_half), count * 30.0 / 61.0, 1.0) << count;
  }
  EXPECT_EQ(non_mated_subjects(subjects, 1), std::vector<std::string>{"cara61"});
  EXPECT_THROW(non_mated_subjects(subjects, 61), Error);
  EXPECT_THROW(non_mated_subjects({}, 1), Error);
}

}  // namespace
}  // namespace mpuface::eval
