// Open-set identification (NIST FRTE 1:N, Grother, Ngan & Hanaoka, NISTIR 8271): searches of
// enrolled subjects ("mated") and of subjects left out of the gallery ("non-mated"), each
// reduced to its ranked candidates. At a threshold T, a non-mated search is a false positive
// when its top score is >= T (FPIR: their share), and a mated one a miss unless its mate is rank
// 1 with a score >= T (FNIR). The threshold for a target FPIR is the lowest one that keeps the
// FPIR at or under it; with T = 0 FNIR is the closed-set miss rate at rank 1 (or rank 10).
#pragma once

#include <cstddef>
#include <vector>

#include "eval/metrics.hpp"

namespace mpuface::eval {

struct OpenSetPoint {
  double target_fpir = 0;
  double threshold = 0;  // the lowest score threshold with FPIR <= target (-inf: any score)
  double fpir = 0;       // at that threshold
  double fnir = 1;
  Interval fnir_ci;       // 95 % Clopper-Pearson over the mated searches
  bool resolved = false;  // at least 3 / target non-mated searches (3,000 for 0.1 %)
};

struct OpenSet {
  std::size_t mated = 0, non_mated = 0;    // searches (a failure to acquire counts: a miss, or
                                           // a non-mated search that returns nothing)
  double fnir_rank1 = 1, fnir_rank10 = 1;  // T = 0; every FNIR is 1 without mated searches
  std::vector<OpenSetPoint> points;        // one a target, in the order given
};

// What a search's score is: its top candidate's score, or the decision score of the per-probe
// normalisation (ProbeRank::decision, identify/probe_norm.hpp), as calibrated galleries decide.
enum class OpenSetScore { kTop, kProbeNormalised };

// FPIR and FNIR at one threshold; `found` = mated searches whose mate is rank 1 at >= it.
struct OpenSetRates {
  double fpir = 0, fnir = 1;
  std::size_t found = 0;
};
OpenSetRates open_set_rates(const std::vector<ProbeRank>& ranks,
                            const std::vector<std::size_t>& mated,
                            const std::vector<std::size_t>& non_mated, double threshold,
                            OpenSetScore score = OpenSetScore::kTop);

// `mated` and `non_mated` index `ranks` (probe_ranks of the score matrix). Error(kUsage) for an
// index out of range or a target outside (0, 1).
OpenSet open_set(const std::vector<ProbeRank>& ranks, const std::vector<std::size_t>& mated,
                 const std::vector<std::size_t>& non_mated,
                 const std::vector<double>& target_fpir = {0.1, 0.05, 0.01, 0.001},
                 OpenSetScore score = OpenSetScore::kTop);

}  // namespace mpuface::eval
