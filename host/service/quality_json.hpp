// The "quality" object of every JSON result that prepared a scan (docs/json.md,
// docs/schemas/quality.schema.json): the service's identify, verify and enroll bodies and the
// CLI's --json output of identify, verify, match, enroll, landmarks and gallery list.
#pragma once

#include <optional>

#include <nlohmann/json.hpp>

#include "mpuface/quality.hpp"

namespace mpuface::service {

// {"landmark_method", "landmark_confidence", "fallback_used", "face_located",
//  "location_confidence", "spacing_mm", "depth_step_mm", "noise_mm", "points", "weak"}
nlohmann::json quality_json(const AcquisitionQuality& q);
// The same, or null for none (a template enrolled before its gallery kept quality).
nlohmann::json quality_json(const std::optional<AcquisitionQuality>& q);

}  // namespace mpuface::service
