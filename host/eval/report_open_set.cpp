// The open-set part of the reports (open_set.hpp): FNIR at FPIR 1 % and 0.1 % with their
// thresholds and intervals, and FNIR at rank 1 and 10 with no threshold, for each matcher.
#include <cmath>
#include <string>

#include "eval/report_detail.hpp"

namespace mpuface::eval::detail {

namespace {

std::string pct(double fraction, int decimals) {
  return format("%.*f %%", decimals, 100.0 * fraction);
}

}  // namespace

std::string open_set_section(const EvalReport& r) {
  if (r.non_mated_subjects.empty()) return {};
  std::string out = format(
      "\n## Open-set identification\n\n%zu subjects left out of the gallery: their probes are "
      "the non-mated searches. FPIR = non-mated searches whose score is >= T; FNIR = mated "
      "searches whose mate is not rank 1 with a score >= T (NIST FRTE 1:N). The score is the "
      "top candidate's, or the decision score of the per-probe normalisation (the top score "
      "centred on the next 20 candidates', as calibrated galleries decide). T is the lowest "
      "threshold that keeps FPIR at or under the target; a target is resolved with at least "
      "3 / target non-mated searches. Intervals: 95 %% Clopper-Pearson.\n\n",
      r.non_mated_subjects.size());
  const MatcherEval* first = nullptr;
  for (const MatcherEval& m : r.matchers) {
    if (m.error.empty() && !first) first = &m;
  }
  if (!first) return out;
  std::string header = "| Matcher | score | mated | non-mated | ", rule = "|:---|:---|---:|---:|";
  for (const OpenSetPoint& p : first->open_set.points) {
    header += format("FNIR @ FPIR %g %% (T) | ", 100.0 * p.target_fpir);
    rule += "---:|";
  }
  out += header + "FNIR rank 1, T = 0 | FNIR rank 10, T = 0 |\n" + rule + "---:|---:|\n";
  for (const MatcherEval& m : r.matchers) {
    if (!m.error.empty()) continue;
    for (const auto& [what, o] : {std::pair<const char*, const OpenSet&>{"top", m.open_set},
                                  {"per-probe normalised", m.open_set_probe_norm}}) {
      std::string cells;
      for (const OpenSetPoint& p : o.points) {
        cells += pct(p.fnir, 1) +
                 format(" [%.1f, %.1f] (%.4f)", 100.0 * p.fnir_ci.lo, 100.0 * p.fnir_ci.hi,
                        p.threshold) +
                 (p.resolved ? "" : ", unresolved") + " | ";
      }
      out += "| " + m.name + " | " + what + format(" | %zu | %zu | ", o.mated, o.non_mated) +
             cells + pct(o.fnir_rank1, 1) + " | " + pct(o.fnir_rank10, 1) + " |\n";
    }
  }
  return out;
}

std::string calibrated_section(const EvalReport& r) {
  std::string out;
  for (const MatcherEval& m : r.matchers) {
    if (!m.error.empty() || !m.calibration) continue;
    const GalleryCalibration& c = *m.calibration;
    const CalibratedDecisions& d = m.calibrated;
    if (out.empty()) {
      out =
          "\n## Calibrated decisions\n\nThe thresholds `mpuface calibrate` would store for "
          "this gallery (its cohort's matches: verify at FMR 0.1 % over the impostor pairs, "
          "identify at FPIR 1 % over the members' searches, own subject left out), and what "
          "they do on the probes.\n\n| Matcher | verify threshold | FMR | FNMR | identify "
          "threshold | FNIR | FPIR (non-mated) |\n|:---|---:|---:|---:|---:|---:|---:|\n";
    }
    out += "| " + m.name +
           format(" | %.4f | %s | %s | %.4f | %s | %s |\n", c.verify_threshold,
                  pct(d.verify_fmr, 3).c_str(), pct(d.verify_fnmr, 1).c_str(), c.identify_threshold,
                  pct(d.identify_fnir, 1).c_str(),
                  d.non_mated ? (pct(d.identify_fpir, 1) + format(" of %zu", d.non_mated)).c_str()
                              : "no non-mated searches");
  }
  return out;
}

nlohmann::ordered_json calibrated_json(const MatcherEval& m) {
  if (!m.calibration) return nullptr;
  const GalleryCalibration& c = *m.calibration;
  const CalibratedDecisions& d = m.calibrated;
  const auto number = [](double v) {
    return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr);
  };
  return {{"verify_threshold", number(c.verify_threshold)},
          {"identify_threshold", number(c.identify_threshold)},
          {"verify_fmr", d.verify_fmr},
          {"verify_fnmr", d.verify_fnmr},
          {"identify_fnir", d.identify_fnir},
          {"identify_fpir",
           d.non_mated ? nlohmann::ordered_json(d.identify_fpir) : nlohmann::ordered_json(nullptr)},
          {"mated", d.mated},
          {"non_mated", d.non_mated}};
}

nlohmann::ordered_json open_set_json(const OpenSet& o) {
  nlohmann::ordered_json points = nlohmann::ordered_json::array();
  for (const OpenSetPoint& p : o.points) {
    points.push_back({{"target_fpir", p.target_fpir},
                      {"threshold", std::isfinite(p.threshold) ? nlohmann::ordered_json(p.threshold)
                                                               : nlohmann::ordered_json(nullptr)},
                      {"fpir", p.fpir},
                      {"fnir", p.fnir},
                      {"fnir_ci", {p.fnir_ci.lo, p.fnir_ci.hi}},
                      {"resolved", p.resolved}});
  }
  return {{"mated", o.mated},
          {"non_mated", o.non_mated},
          {"fnir_rank1", o.fnir_rank1},
          {"fnir_rank10", o.fnir_rank10},
          {"points", std::move(points)}};
}

}  // namespace mpuface::eval::detail
