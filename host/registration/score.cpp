// The similarity score of one match (higher = more similar).
//
// Ben Amor et al. (ICPR 2006, Sect. 4) rank matches by the residual of the final alignment, with
// tolerance-based rejection discarding the points that have no counterpart. The residual alone
// rewards a match that rejects most of the probe, so the score multiplies two terms in [0, 1]:
//
//   score = phi * exp(-mse / s0^2),   s0 = 1 mm
//
// phi = inlier_fraction, the share of probe points within the final tolerance of the template
// (the overlap); mse = the mean squared distance of those inliers, so exp(-mse / s0^2) =
// exp(-(rms / s0)^2) is a Gaussian kernel on the RMS deviation with scale s0 ~ a few times the
// scanner noise (0.15 mm) and under the voxel size (1.5 mm). A perfect match scores 1, a match
// with no inliers 0; at equal overlap a residual of 0.3 mm RMS scores 0.91, 1 mm 0.37.
//
// Both terms are weighted by the probe points' heights in the canonical frame
// (IcpSettings::weighting, icp.hpp): phi = sum of the inliers' weights / sum of all weights,
// mse = sum w d^2 / sum w over the inliers, so that the parts expressions move least decide.
#include <cmath>

#include "registration/score.hpp"

namespace mpuface {

double match_score(const MatchResult& r) {
  constexpr double kS0Mm = 1.0;
  if (r.inliers == 0 || !std::isfinite(r.weighted_mse_mm2) || !std::isfinite(r.weighted_fraction)) {
    return 0;
  }
  return r.weighted_fraction * std::exp(-r.weighted_mse_mm2 / (kS0Mm * kS0Mm));
}

}  // namespace mpuface
