#include "cli/identify_decision.hpp"

#include <cmath>
#include <limits>

#include "cli/match_cli.hpp"
#include "identify/probe_norm.hpp"
#include "mpuface/defaults.hpp"

namespace mpuface::cli {

std::optional<GalleryCalibration> decision_calibration(const std::string& gallery_path,
                                                       const std::string& matcher,
                                                       const IdentifySettings& settings) {
  std::optional<GalleryCalibration> c = gallery_calibration(gallery_path, matcher);
  if (c && !identify_calibration_applies(*c, settings.norm, settings.probe_norm)) c.reset();
  return c;
}

IdentifyDecision identify_decision(const std::vector<Candidate>& ranked,
                                   const std::optional<GalleryCalibration>& calibration,
                                   const IdentifySettings& settings) {
  IdentifyDecision d;
  d.calibration = calibration;
  d.threshold = calibration ? calibration->identify_threshold : kDefaultVerifyThreshold;
  d.score = calibration      ? probe_normalised(ranked, settings.probe_norm)
            : ranked.empty() ? std::numeric_limits<double>::quiet_NaN()
                             : ranked.front().normalised_score;
  d.mate_found = std::isfinite(d.score) && d.score >= d.threshold;
  return d;
}

nlohmann::json decision_json(const IdentifyDecision& d, const std::vector<Candidate>& ranked) {
  const std::optional<GalleryCalibration>& c = d.calibration;
  const auto number = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nullptr; };
  return {{"mate_found", d.mate_found},
          {"subject", d.mate_found && !ranked.empty() ? nlohmann::json(ranked.front().subject)
                                                      : nlohmann::json(nullptr)},
          {"score", number(d.score)},
          {"threshold", number(d.threshold)},
          {"calibrated", c.has_value()},
          {"target_fpir", c ? nlohmann::json(c->target_fpir) : nlohmann::json(nullptr)},
          {"calibrated_templates", c ? nlohmann::json(c->templates) : nlohmann::json(nullptr)}};
}

nlohmann::json candidate_json(const Candidate& c) {
  return {{"rank", c.rank},
          {"subject", c.subject},
          {"score", c.result.score},
          {"normalised_score", c.normalised_score},
          {"mse_mm2", c.result.mse_mm2},
          {"mse", c.result.mse_mm2},
          {"inlier_fraction", c.result.inlier_fraction},
          {"template_id", c.template_id},
          {"iterations", c.result.iterations},
          {"converged", c.result.converged}};
}

}  // namespace mpuface::cli
