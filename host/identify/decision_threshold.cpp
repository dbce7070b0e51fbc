#include "identify/decision_threshold.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>

namespace mpuface {

double threshold_for_rate(std::vector<double> scores, std::size_t total, double target) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  scores.erase(
      std::remove_if(scores.begin(), scores.end(), [](double s) { return !std::isfinite(s); }),
      scores.end());
  // At most `allowed` may reach the threshold: it lies just above the (allowed + 1)-th highest
  // score (ties above it count too, so fewer may reach it).
  const auto allowed =
      static_cast<std::size_t>(std::floor(target * static_cast<double>(total) + 1e-9));
  if (allowed >= scores.size()) return -kInf;
  std::nth_element(scores.begin(), scores.begin() + static_cast<std::ptrdiff_t>(allowed),
                   scores.end(), std::greater<>());
  return std::nextafter(scores[allowed], kInf);
}

}  // namespace mpuface
