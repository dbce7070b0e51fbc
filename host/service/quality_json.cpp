#include "service/quality_json.hpp"

namespace mpuface::service {

nlohmann::json quality_json(const AcquisitionQuality& q) {
  return {{"landmark_method", q.landmark_method},
          {"landmark_confidence", q.landmark_confidence},
          {"fallback_used", q.fallback_used},
          {"face_located", q.face_located},
          {"location_confidence", q.location_confidence},
          {"spacing_mm", q.spacing_mm},
          {"depth_step_mm", q.depth_step_mm},
          {"noise_mm", q.noise_mm},
          {"points", q.points},
          {"weak", q.weak}};
}

nlohmann::json quality_json(const std::optional<AcquisitionQuality>& q) {
  return q ? quality_json(*q) : nlohmann::json(nullptr);
}

}  // namespace mpuface::service
