// Decision thresholds from the cohort's matches (cohort.hpp): each member's probe against the
// templates of the other subjects is a set of impostor pairs (verification: the raw score at a
// target FMR) and one non-mated search of the gallery with its own subject left out
// (identification: the normalised top score at a target FPIR, NIST FRTE 1:N). Measured on the
// gallery as it is, so the identification threshold holds for its size: a gallery that has
// grown needs the calibration again (GalleryCalibration::templates says when it was made).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "identify/probe_norm.hpp"
#include "identify/score_norm.hpp"
#include "store/gallery_store.hpp"

namespace mpuface {

struct CalibrationTargets {
  double fmr = 0.001;  // verification: impostor pairs accepted, at most
  double fpir = 0.01;  // identification: non-mated searches that name someone, at most
};

// `raw`: the members x items raw scores, row-major, NaN where a pair was not matched (a member
// against its own subject's templates); `member_subjects` and `item_subjects` name each row's
// and column's subject; `norms` (one per item, or empty: no normalisation) and `scale`
// normalise them as identification does, each member's score with the item's statistics left
// without it (without_score). A search's decision score is its top score normalised by its other
// subjects' best scores (probe_norm.hpp). Error(kUsage) for sizes that disagree or targets
// outside (0, 1).
GalleryCalibration calibrate_thresholds(const std::vector<double>& raw,
                                        const std::vector<std::string>& member_subjects,
                                        const std::vector<std::string>& item_subjects,
                                        const std::vector<CohortStats>& norms,
                                        const CohortScale& scale, const ScoreNormSettings& norm,
                                        const CalibrationTargets& targets,
                                        const ProbeNormSettings& probe_norm = {});

// Whether identification under `norm` and `probe_norm` decides on the scale
// c.identify_threshold was measured on (the same normalisations, the same weights); verify's
// threshold is on the raw score and applies whatever the normalisation.
bool identify_calibration_applies(const GalleryCalibration& c, const ScoreNormSettings& norm,
                                  const ProbeNormSettings& probe_norm = {});

// Error(kUsage) unless both targets lie in (0, 1).
void check_targets(const CalibrationTargets& targets);

}  // namespace mpuface
