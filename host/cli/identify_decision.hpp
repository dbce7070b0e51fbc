// The open-set decision and the candidate JSON that `identify` and `search` share: the top
// candidate names a mate when its decision score reaches the gallery's calibrated threshold
// (`mpuface calibrate`), or, uncalibrated, when its normalised score reaches the default.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "enroll/calibrate.hpp"
#include "identify/identify.hpp"

namespace mpuface::cli {

struct IdentifyDecision {
  // Calibrated: the top normalised score centred on the next candidates' (probe_norm.hpp)
  // against the calibrated threshold; else the top normalised score against the default.
  std::optional<GalleryCalibration> calibration;
  double threshold = 0;
  double score = 0;  // NaN without candidates
  bool mate_found = false;
};

// The gallery's calibration for `matcher` where it was measured under these settings (another
// normalisation is another scale); nullopt: the uncalibrated default applies.
std::optional<GalleryCalibration> decision_calibration(const std::string& gallery_path,
                                                       const std::string& matcher,
                                                       const IdentifySettings& settings);
// `ranked`: every subject's candidate, best first (IdentifySettings::top_k = 0).
IdentifyDecision identify_decision(const std::vector<Candidate>& ranked,
                                   const std::optional<GalleryCalibration>& calibration,
                                   const IdentifySettings& settings);

// {"mate_found", "subject", "score", "threshold", "calibrated", "target_fpir",
// "calibrated_templates"} (docs/schemas/cli-identify.schema.json).
nlohmann::json decision_json(const IdentifyDecision& d, const std::vector<Candidate>& ranked);
// One candidate (docs/schemas/candidate.schema.json).
nlohmann::json candidate_json(const Candidate& c);

}  // namespace mpuface::cli
