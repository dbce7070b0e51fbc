// The matching and scoring steps of run_eval (eval.cpp).
#pragma once

#include <vector>

#include "eval/eval.hpp"

namespace mpuface::eval {

// The matcher on every (acquired probe x template) pair, in chunks of probes so that progress
// shows; NaN rows for the probes that were not acquired.
// With `cohort` (the enrolled gallery, item order) and s.norm enabled, the scores are then
// normalised against the gallery's own scans as cohort (EvalSettings::norm).
void run_matcher(MatcherEval& m, const EvalSettings& s, const std::vector<GalleryItem>& items,
                 const std::vector<BenchProbe>& probes, const EvalProgress& progress,
                 const BenchGallery* cohort = nullptr);

// Ranks, identification rates per category and over all probes, verification rates and score
// histograms from m.scores.
void score(MatcherEval& m, const EvalReport& r, const EvalSettings& s);

// Rank-1 against the first N gallery columns, for each N of s.gallery_sizes (at most the
// gallery).
void score_scale(EvalReport& r, const EvalSettings& s);

}  // namespace mpuface::eval
