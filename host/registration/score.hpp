// The similarity score of one match (higher = more similar): score = phi * exp(-mse / s0^2),
// documented with its derivation in score.cpp.
#pragma once

#include "registration/icp.hpp"

namespace mpuface {

double match_score(const MatchResult& r);

}  // namespace mpuface
