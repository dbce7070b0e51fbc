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
      "the non-mated searches. FPIR = non-mated searches whose top candidate scores >= T; FNIR "
      "= mated searches whose mate is not rank 1 with a score >= T (NIST FRTE 1:N). T is the "
      "lowest threshold that keeps FPIR at or under the target; a target is resolved with at "
      "least 3 / target non-mated searches. Intervals: 95 %% Clopper-Pearson.\n\n",
      r.non_mated_subjects.size());
  out +=
      "| Matcher | mated | non-mated | FNIR @ FPIR 1 % (T) | FNIR @ FPIR 0.1 % (T) | FNIR rank 1, "
      "T = 0 "
      "| FNIR rank 10, T = 0 |\n|:---|---:|---:|---:|---:|---:|---:|\n";
  for (const MatcherEval& m : r.matchers) {
    if (!m.error.empty()) continue;
    const OpenSet& o = m.open_set;
    std::string cells;
    for (const OpenSetPoint& p : o.points) {
      cells +=
          pct(p.fnir, 1) +
          format(" [%.1f, %.1f] (%.4f)", 100.0 * p.fnir_ci.lo, 100.0 * p.fnir_ci.hi, p.threshold) +
          (p.resolved ? "" : ", unresolved") + " | ";
    }
    out += "| " + m.name + format(" | %zu | %zu | ", o.mated, o.non_mated) + cells +
           pct(o.fnir_rank1, 1) + " | " + pct(o.fnir_rank10, 1) + " |\n";
  }
  return out;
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
