// The threshold of a decision "score >= T" for a target false-positive rate over a set of
// comparisons that should all be rejected (impostor pairs, non-mated searches): the lowest T at
// which at most floor(target x total) of them reach it. Shared by the gallery's calibration and
// the evaluation's open-set figures.
#pragma once

#include <cstddef>
#include <vector>

namespace mpuface {

// `scores`: the finite scores of the comparisons (any order; NaNs are dropped), `total` all of
// them (those that returned no score count as rejected). Returns -infinity where every score may
// pass (fewer than target x total + 1 scores), else just above the (k + 1)-th highest score.
double threshold_for_rate(std::vector<double> scores, std::size_t total, double target);

}  // namespace mpuface
