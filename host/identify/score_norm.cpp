// Z-norm blended with the raw score (score_norm.hpp).
#include "identify/score_norm.hpp"

#include <algorithm>
#include <cmath>

namespace mpuface {

namespace {

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  const std::size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid), v.end());
  const double upper = v[mid];
  if (v.size() % 2 == 1) return upper;
  const double lower = *std::max_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid));
  return 0.5 * (lower + upper);
}

}  // namespace

CohortStats cohort_stats(const std::vector<double>& impostor_scores) {
  CohortStats out;
  double sum = 0;
  for (const double s : impostor_scores) {
    if (!std::isfinite(s)) continue;
    sum += s;
    ++out.members;
  }
  if (out.members == 0) return out;
  out.mean = sum / static_cast<double>(out.members);
  double sq = 0;
  for (const double s : impostor_scores) {
    if (std::isfinite(s)) sq += (s - out.mean) * (s - out.mean);
  }
  out.sd = std::sqrt(sq / static_cast<double>(out.members));
  return out;
}

CohortStats without_score(const CohortStats& t, double score) {
  CohortStats out;
  if (t.members < 2 || !std::isfinite(score)) return t.members < 2 ? out : t;
  const double n = static_cast<double>(t.members);
  out.members = t.members - 1;
  const double m = static_cast<double>(out.members);
  out.mean = (n * t.mean - score) / m;
  // Population variance from the sum of squares: n (sd^2 + mean^2) = sum of x^2.
  const double squares = n * (t.sd * t.sd + t.mean * t.mean) - score * score;
  out.sd = std::sqrt(std::max(0.0, squares / m - out.mean * out.mean));
  return out;
}

CohortScale cohort_scale(const std::vector<CohortStats>& templates) {
  std::vector<double> means, sds;
  for (const CohortStats& t : templates) {
    if (t.members < 2 || !(t.sd > 0)) continue;
    means.push_back(t.mean);
    sds.push_back(t.sd);
  }
  CohortScale out;
  if (means.empty()) return out;
  out.mean = median(std::move(means));
  out.sd = median(std::move(sds));
  return out;
}

double normalise_score(double raw, const CohortStats& t, const CohortScale& scale,
                       const ScoreNormSettings& settings) {
  if (!settings.enabled || !std::isfinite(raw) || !scale.valid() ||
      t.members < settings.min_members || !std::isfinite(t.mean) || !std::isfinite(t.sd)) {
    return raw;
  }
  const double sd = std::max(t.sd, settings.min_sd_fraction * scale.sd);
  const double z = scale.mean + scale.sd * (raw - t.mean) / sd;  // Auckenthaler et al., eq. 2
  return (1.0 - settings.weight) * raw + settings.weight * z;
}

}  // namespace mpuface
