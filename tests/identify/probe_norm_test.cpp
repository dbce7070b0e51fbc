// The per-probe normalisation of open-set decisions (identify/probe_norm.hpp) against the
// formula written out, across sizes and edge cases: too few other subjects, NaNs among them,
// the normalisation off, and the candidate-list form.
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "identify/identify.hpp"
#include "identify/probe_norm.hpp"

namespace mpuface {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// s1 + a (s1 - mean of the first `others` finite scores), when at least min_others of them.
double oracle(double top, const std::vector<double>& others, const ProbeNormSettings& s) {
  std::vector<double> used;
  for (const double x : others) {
    if (used.size() < s.others && std::isfinite(x)) used.push_back(x);
  }
  if (!s.enabled || used.size() < s.min_others || used.empty()) return top;
  double mean = 0;
  for (const double x : used) mean += x / double(used.size());
  return top + s.weight * (top - mean);
}

TEST(ProbeNorm, MatchesTheFormulaAcrossSizes) {
  std::mt19937 rng(8271);
  std::uniform_real_distribution<double> score(0.2, 0.9);
  for (const std::size_t n : {0u, 1u, 4u, 5u, 6u, 20u, 21u, 300u}) {
    for (const double weight : {0.0, 0.5, 1.0, 2.0}) {
      ProbeNormSettings s;
      s.weight = weight;
      const double top = score(rng);
      std::vector<double> others(n);
      for (double& x : others) x = score(rng) * top;
      EXPECT_NEAR(probe_normalised(top, others, s), oracle(top, others, s), 1e-12)
          << n << " others, weight " << weight;
    }
  }
}

TEST(ProbeNorm, SmallGalleriesNaNsAndOff) {
  const std::vector<double> four{0.5, 0.4, 0.3, 0.2};
  EXPECT_EQ(probe_normalised(0.7, four), 0.7);  // fewer than min_others: the top score
  const std::vector<double> with_nans{0.5, kNaN, 0.4, 0.3, kNaN, 0.2, 0.1};
  EXPECT_NEAR(probe_normalised(0.7, with_nans), 0.7 + (0.7 - 0.3), 1e-12);  // five finite
  ProbeNormSettings off;
  off.enabled = false;
  EXPECT_EQ(probe_normalised(0.7, with_nans, off), 0.7);
  EXPECT_TRUE(std::isnan(probe_normalised(kNaN, with_nans)));
  EXPECT_TRUE(std::isnan(probe_normalised(std::vector<Candidate>{})));
}

// A probe whose other candidates score low is more surely enrolled than one whose others score
// as high: the same top score decides differently.
TEST(ProbeNorm, RanksTheCandidatesOwnScoresAndSeparatesDistinctFromAmbiguous) {
  std::vector<Candidate> distinct(8), ambiguous(8);
  for (std::size_t i = 0; i < 8; ++i) {
    distinct[i].normalised_score = i == 0 ? 0.7 : 0.3;
    ambiguous[i].normalised_score = i == 0 ? 0.7 : 0.65;
  }
  EXPECT_NEAR(probe_normalised(distinct), 0.7 + 0.4, 1e-12);
  EXPECT_NEAR(probe_normalised(ambiguous), 0.7 + 0.05, 1e-12);
  // Only the next `others` candidates count.
  ProbeNormSettings s;
  s.others = 5;
  ambiguous[7].normalised_score = -10;
  EXPECT_NEAR(probe_normalised(ambiguous, s), 0.75, 1e-12);
}

}  // namespace
}  // namespace mpuface
