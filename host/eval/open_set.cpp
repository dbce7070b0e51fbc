#include "eval/open_set.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <string>

#include "identify/decision_threshold.hpp"
#include "mpuface/error.hpp"

namespace mpuface::eval {

namespace {

void check(const std::vector<std::size_t>& rows, std::size_t n, const char* what) {
  for (const std::size_t r : rows) {
    if (r >= n) {
      throw Error(ErrorKind::kUsage, std::string("open_set: ") + what + " row " +
                                         std::to_string(r) + " of " + std::to_string(n));
    }
  }
}

// The score of a non-mated search: its best candidate's (NaN: it returned none), or its
// decision score.
double top_score(const ProbeRank& r, OpenSetScore score) {
  return score == OpenSetScore::kTop ? r.best_impostor : r.decision;
}

// A mated search's score where its mate is rank 1.
double mate_score(const ProbeRank& r, OpenSetScore score) {
  return score == OpenSetScore::kTop ? r.genuine : r.decision;
}

double share(std::size_t k, std::size_t n) {
  return n ? static_cast<double>(k) / static_cast<double>(n) : 0.0;
}

}  // namespace

OpenSetRates open_set_rates(const std::vector<ProbeRank>& ranks,
                            const std::vector<std::size_t>& mated,
                            const std::vector<std::size_t>& non_mated, double threshold,
                            OpenSetScore score) {
  OpenSetRates out;
  std::size_t false_positives = 0;
  for (const std::size_t r : non_mated) {
    false_positives += top_score(ranks[r], score) >= threshold ? 1 : 0;  // NaN: none
  }
  for (const std::size_t r : mated) {
    out.found += ranks[r].rank == 1 && mate_score(ranks[r], score) >= threshold ? 1 : 0;
  }
  out.fpir = share(false_positives, non_mated.size());
  out.fnir = 1.0 - share(out.found, mated.size());
  return out;
}

OpenSet open_set(const std::vector<ProbeRank>& ranks, const std::vector<std::size_t>& mated,
                 const std::vector<std::size_t>& non_mated, const std::vector<double>& target_fpir,
                 OpenSetScore score) {
  check(mated, ranks.size(), "mated");
  check(non_mated, ranks.size(), "non-mated");
  OpenSet out;
  out.mated = mated.size();
  out.non_mated = non_mated.size();
  std::size_t rank1 = 0, rank10 = 0;
  for (const std::size_t r : mated) {
    rank1 += ranks[r].rank == 1 ? 1 : 0;
    rank10 += ranks[r].rank >= 1 && ranks[r].rank <= 10 ? 1 : 0;
  }
  out.fnir_rank1 = 1.0 - share(rank1, out.mated);
  out.fnir_rank10 = 1.0 - share(rank10, out.mated);
  // The non-mated top scores.
  std::vector<double> top;
  for (const std::size_t r : non_mated) {
    if (std::isfinite(top_score(ranks[r], score))) top.push_back(top_score(ranks[r], score));
  }
  for (const double target : target_fpir) {
    if (!(target > 0 && target < 1)) {
      throw Error(ErrorKind::kUsage, "open_set: a target FPIR must lie in (0, 1)");
    }
    OpenSetPoint p;
    p.target_fpir = target;
    p.resolved = static_cast<double>(out.non_mated) * target >= 3.0;
    p.threshold = threshold_for_rate(top, out.non_mated, target);
    const OpenSetRates at = open_set_rates(ranks, mated, non_mated, p.threshold, score);
    p.fpir = at.fpir;
    p.fnir = at.fnir;
    const Interval hits = clopper_pearson(at.found, out.mated);
    p.fnir_ci = {1.0 - hits.hi, 1.0 - hits.lo};
    out.points.push_back(p);
  }
  return out;
}

}  // namespace mpuface::eval
