#include "identify/probe_norm.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "identify/identify.hpp"

namespace mpuface {

double probe_normalised(double top, const std::vector<double>& others_best_first,
                        const ProbeNormSettings& settings) {
  if (std::isnan(top)) return top;
  const double a = settings.weight_in_use();
  if (a == 0 || !std::isfinite(top)) return top;
  double sum = 0;
  std::size_t n = 0;
  for (const double s : others_best_first) {
    if (n == settings.others) break;
    if (!std::isfinite(s)) continue;
    sum += s;
    ++n;
  }
  if (n < settings.min_others || n == 0) return top;
  return top + a * (top - sum / static_cast<double>(n));  // the equation above
}

double probe_normalised(const std::vector<Candidate>& ranked, const ProbeNormSettings& settings) {
  if (ranked.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::vector<double> others;
  others.reserve(std::min(ranked.size() - 1, settings.others));
  for (std::size_t i = 1; i < ranked.size() && others.size() < settings.others; ++i) {
    others.push_back(ranked[i].normalised_score);
  }
  return probe_normalised(ranked.front().normalised_score, others, settings);
}

}  // namespace mpuface
