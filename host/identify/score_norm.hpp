// Per-template score normalisation against a cohort of impostors: Z-norm (Auckenthaler,
// Carey & Lloyd-Thomas, "Score normalization for text-independent speaker verification
// systems", DSP 2000, eq. 2: s' = (s - mu_t) / sigma_t, with mu_t and sigma_t the template's
// score statistics over impostor scans), blended with the raw score.
//
// Why a blend: a template that scores high against every face (a "hub": an average face, a
// smooth capture) beats the mate of a deformed or noisy probe by a few hundredths. Z-norm lowers
// it, but the pure Z-score also amplifies the noise of the statistics of ~60-300 impostors and
// loses probes elsewhere; the blend keeps most of the gain (docs/results.md, "Score
// normalisation" holds the table that chose the weight).
//
//   n = (1 - a) s + a (mu_c + sigma_c (s - mu_t) / sigma_t)
//
// mu_c and sigma_c are the cohort's typical template (the medians of mu_t and sigma_t over the
// templates), so n = s for a template whose impostors score as most templates' do, and n stays
// on the raw score's scale (verification thresholds of the raw score keep their meaning).
#pragma once

#include <cstddef>
#include <vector>

namespace mpuface {

// One template's statistics over the cohort members of other subjects.
struct CohortStats {
  double mean = 0;
  double sd = 0;
  std::size_t members = 0;  // impostor scores they came from; 0 = none (no normalisation)
};

// The cohort's typical template: medians of the templates' mean and sd.
struct CohortScale {
  double mean = 0;
  double sd = 0;
  bool valid() const { return sd > 0; }
};

struct ScoreNormSettings {
  bool enabled = true;
  double weight = 0.33;  // a: 0 = the raw score, 1 = the pure Z-score (rescaled)
  // Fewer impostor scores than this leave a template's score raw: the statistics of a handful
  // of faces are noise (measured: at 19 impostors the blend moved rank-1 by -3..+1 of ~110).
  std::size_t min_members = 30;
  // sigma_t below this fraction of sigma_c is raised to it (a template that scored alike against
  // every member would otherwise be scaled without bound).
  double min_sd_fraction = 0.25;
};

// Mean and (population) standard deviation of the finite scores; members = their count.
CohortStats cohort_stats(const std::vector<double>& impostor_scores);
// The statistics of `t` without one of the scores they were taken over (leave-one-out): what a
// probe outside the cohort would be normalised with, where `score` is a member's own.
CohortStats without_score(const CohortStats& t, double score);

// Medians over the templates with at least two members and a spread. (min_members applies when
// a score is normalised, so that a small cohort is stored and measured alike, and only its use
// waits for enough members.)
CohortScale cohort_scale(const std::vector<CohortStats>& templates);

// The blended score above; the raw score when normalisation is off, the template has too few
// members or the scale is invalid. A non-finite raw score stays as it is.
double normalise_score(double raw, const CohortStats& t, const CohortScale& scale,
                       const ScoreNormSettings& settings = {});

}  // namespace mpuface
