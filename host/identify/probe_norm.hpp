// Per-probe score normalisation for open-set decisions ("is the top candidate enrolled at
// all?"). A probe of a noisy or deformed capture scores low against every template, its mate
// included; a smooth one scores high against all. The top score alone mixes both. T-norm
// (Auckenthaler, Carey & Lloyd-Thomas, DSP 2000, eq. 3) normalises a probe's score by its scores
// against a cohort of impostors; in 1:N search the probe's scores against the gallery's other
// subjects are that cohort, measured in the same launch at no cost. The decision score is the top
// score centred on the next `others` subjects' scores, blended with the top score:
//
//   d = s_1 + a (s_1 - mean(s_2 .. s_{1+others}))
//
// Centred, not divided by their spread: at 30 subjects that spread is too noisy to divide by
// (docs/results.md, "Per-probe normalisation", has the table that chose this form, a and N).
// It decides; it does not rank: d is increasing in s_1 for a fixed probe, so the ranking stays
// the candidates' own.
#pragma once

#include <cstddef>
#include <vector>

namespace mpuface {

struct Candidate;

struct ProbeNormSettings {
  bool enabled = true;
  double weight = 1.0;         // a: 0 = the top score itself
  std::size_t others = 20;     // the subjects after the top one that the mean is taken over
  std::size_t min_others = 5;  // fewer of them (a small gallery): the top score itself
  double weight_in_use() const { return enabled ? weight : 0.0; }
};

// d from the top score and the scores of the subjects after it, best first (NaNs skipped);
// NaN when `top` is NaN.
double probe_normalised(double top, const std::vector<double>& others_best_first,
                        const ProbeNormSettings& settings = {});
// The same from ranked candidates, one a subject (IdentifySettings::per_subject), on their
// normalised_score (the ranking score); NaN for none.
double probe_normalised(const std::vector<Candidate>& ranked,
                        const ProbeNormSettings& settings = {});

}  // namespace mpuface
