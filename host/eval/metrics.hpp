// Biometric error rates from a score matrix, after ISO/IEC 19795-1 and bob.measure:
// identification (rank of the mate, CMC, rank-1 with a Clopper-Pearson interval) and
// verification (ROC and DET points, EER, FNMR at a fixed FMR, score histograms). Scores are
// similarities: higher = more alike. A probe that could not be compared (failure to acquire)
// has NaN in its row and counts as a miss at every rank.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "identify/probe_norm.hpp"

namespace mpuface::eval {

// Row p = probe p, column g = gallery template g, row-major. Several templates may share a
// subject (its best score counts in identification).
struct ScoreMatrix {
  std::vector<std::string> probe_labels;  // unique, e.g. "cara7_sonrisa"
  std::vector<std::string> probe_subjects;
  std::vector<std::string> gallery_labels;  // unique, e.g. "cara7_frontal1"
  std::vector<std::string> gallery_subjects;
  std::vector<double> scores;  // probes x gallery; NaN = not compared

  std::size_t rows() const { return probe_labels.size(); }
  std::size_t cols() const { return gallery_labels.size(); }
  double at(std::size_t p, std::size_t g) const { return scores[p * cols() + g]; }
  // Throws Error(kUsage) when the sizes disagree or a label repeats.
  void validate() const;
};

// Per probe: the mate's rank among the gallery subjects (1 = first) or 0 when the probe has no
// mate in the gallery or was not compared (a miss at every rank). Ties count against the mate:
// rank = 1 + the number of other subjects whose best score is >= the mate's best score.
struct ProbeRank {
  std::size_t rank = 0;
  double genuine = 0;        // the mate subject's best score (NaN when none)
  double best_impostor = 0;  // the best other subject's score (NaN when none)
  std::string best_impostor_subject;
  // The open-set decision's score (identify/probe_norm.hpp): the top subject's score centred on
  // the next subjects' (NaN when the probe scored against none).
  double decision = 0;
};
std::vector<ProbeRank> probe_ranks(const ScoreMatrix& m, const ProbeNormSettings& probe_norm = {});

// Two-sided Clopper-Pearson interval of k successes in n trials (exact binomial), confidence
// `level` (0.95 = 95 %). n = 0 gives [0, 1].
struct Interval {
  double lo = 0, hi = 1;
};
Interval clopper_pearson(std::size_t k, std::size_t n, double level = 0.95);

struct Identification {
  std::size_t probes = 0, hits = 0;  // hits = rank-1 hits; probes include failures
  double rank1 = 0;                  // hits / probes (0 when no probes)
  Interval rank1_ci;                 // 95 % Clopper-Pearson
  std::vector<double> cmc;           // cmc[r - 1] = share of probes with 1 <= rank <= r
};
// Over the probes in `rows` (indices into the ranks), CMC up to max_rank.
Identification identification(const std::vector<ProbeRank>& ranks,
                              const std::vector<std::size_t>& rows, std::size_t max_rank = 10);

// One operating point: a comparison is a match when score >= threshold.
struct OperatingPoint {
  double threshold = 0;
  double fmr = 0;   // impostor scores >= threshold / impostor scores
  double fnmr = 0;  // genuine scores < threshold / genuine scores
};

struct Verification {
  std::size_t genuine = 0, impostor = 0;  // completed comparisons (NaN pairs excluded)
  std::size_t not_compared = 0;           // NaN pairs (failure to acquire)
  // Every distinct threshold, ascending (FMR and FNMR monotone), plus the end points.
  std::vector<OperatingPoint> curve;
  double eer = 0;  // (FMR + FNMR) / 2 where |FMR - FNMR| is smallest (bob convention)
  double eer_threshold = 0;
  double fnmr_at_fmr_1e2 = 0;  // smallest FNMR over the points with FMR <= 1 %
  double fnmr_at_fmr_1e3 = 0;  // ... with FMR <= 0.1 %
  double threshold_at_fmr_1e2 = 0, threshold_at_fmr_1e3 = 0;
};
// Genuine pairs: probe subject == gallery subject (every template of the mate); the rest are
// impostors. Only the probes in `rows` (all when empty).
Verification verification(const ScoreMatrix& m, const std::vector<std::size_t>& rows = {});

// The smallest FNMR over the curve's points with FMR <= target (1 when none qualifies); also the
// threshold it happens at.
OperatingPoint fnmr_at_fmr(const std::vector<OperatingPoint>& curve, double target_fmr);

// Genuine and impostor score histograms over one common range [lo, hi] (the finite scores'
// min and max), `bins` equal bins, the maximum in the last bin.
struct ScoreHistograms {
  double lo = 0, hi = 1;
  std::vector<std::size_t> genuine, impostor;
};
ScoreHistograms score_histograms(const ScoreMatrix& m, std::size_t bins = 50);

}  // namespace mpuface::eval
