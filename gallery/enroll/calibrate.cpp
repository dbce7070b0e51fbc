#include "enroll/calibrate.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <map>

#include "identify/decision_threshold.hpp"
#include "mpuface/error.hpp"

namespace mpuface {

GalleryCalibration calibrate_thresholds(const std::vector<double>& raw,
                                        const std::vector<std::string>& member_subjects,
                                        const std::vector<std::string>& item_subjects,
                                        const std::vector<CohortStats>& norms,
                                        const CohortScale& scale, const ScoreNormSettings& norm,
                                        const CalibrationTargets& targets,
                                        const ProbeNormSettings& probe_norm) {
  const std::size_t members = member_subjects.size(), items = item_subjects.size();
  if (raw.size() != members * items || (!norms.empty() && norms.size() != items)) {
    throw Error(ErrorKind::kUsage, "calibrate: " + std::to_string(raw.size()) + " scores for " +
                                       std::to_string(members) + " members x " +
                                       std::to_string(items) + " templates");
  }
  check_targets(targets);
  const bool normalised = !norms.empty() && scale.valid() && norm.enabled;
  std::vector<double> impostor, top;
  std::map<std::string, double> by_subject;  // a search's best score of each other subject
  for (std::size_t m = 0; m < members; ++m) {
    by_subject.clear();
    for (std::size_t i = 0; i < items; ++i) {
      if (item_subjects[i] == member_subjects[m]) continue;  // genuine: not an impostor pair
      const double s = raw[m * items + i];
      if (!std::isfinite(s)) continue;
      impostor.push_back(s);
      // Normalised with the item's statistics without this member's own score: a real
      // non-mated probe is no member of the cohort (Auckenthaler et al. 2000 keep the cohort
      // apart from the test data).
      const double n = normalised ? normalise_score(s, without_score(norms[i], s), scale, norm) : s;
      const auto [it, first] = by_subject.emplace(item_subjects[i], n);
      if (!first && n > it->second) it->second = n;
    }
    // The search's candidates, best first, and its decision score as identification makes it.
    std::vector<double> ranked;
    for (const auto& [subject, score] : by_subject) ranked.push_back(score);
    std::sort(ranked.begin(), ranked.end(), std::greater<>());
    if (ranked.empty()) {
      top.push_back(std::numeric_limits<double>::quiet_NaN());
      continue;
    }
    const double best = ranked.front();
    ranked.erase(ranked.begin());
    top.push_back(probe_normalised(best, ranked, probe_norm));
  }
  GalleryCalibration c;
  c.target_fmr = targets.fmr;
  c.target_fpir = targets.fpir;
  c.impostor_pairs = impostor.size();
  c.searches = members;
  c.templates = items;
  c.verify_threshold = threshold_for_rate(impostor, impostor.size(), targets.fmr);
  c.identify_threshold = threshold_for_rate(top, members, targets.fpir);
  c.normalised = norm.enabled;
  c.norm_weight = norm.weight;
  c.probe_norm_weight = probe_norm.weight_in_use();
  c.probe_norm_others = c.probe_norm_weight == 0 ? 0 : probe_norm.others;
  return c;
}

bool identify_calibration_applies(const GalleryCalibration& c, const ScoreNormSettings& norm,
                                  const ProbeNormSettings& probe_norm) {
  const double weight = probe_norm.weight_in_use();
  const bool same_probe_norm =
      c.probe_norm_weight == weight && (weight == 0 || c.probe_norm_others == probe_norm.others);
  return same_probe_norm && c.normalised == norm.enabled &&
         (!norm.enabled || c.norm_weight == norm.weight);
}

void check_targets(const CalibrationTargets& targets) {
  for (const double t : {targets.fmr, targets.fpir}) {
    if (!(t > 0 && t < 1)) throw Error(ErrorKind::kUsage, "calibrate: a target must lie in (0, 1)");
  }
}

}  // namespace mpuface
