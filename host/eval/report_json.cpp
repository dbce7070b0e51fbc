// report.json ("Machine-readable output"): the keys {"protocol", "dataset",
// "seed", "matchers": {NAME: {"ms_per_match", "eer", "fnmr_at_fmr_0.001", "categories":
// {CATEGORY: {"probes", "hits", "rank1"}}}}} with rank1 a fraction, plus what a reader needs
// to judge them: failures (ISO/IEC 19795-1 FTE/FTA), the 95 % Clopper-Pearson interval, the
// CMC, both FMR operating points, the comparison counts and the time per stage.
// ordered_json keeps the keys in the order written, so the file reads like the report.
#include <nlohmann/json.hpp>

#include "eval/report.hpp"
#include "eval/report_detail.hpp"

namespace mpuface::eval {
namespace {

using nlohmann::ordered_json;

// nlohmann writes NaN and infinities as null; rates of an empty set stay numbers (0).
ordered_json identification_json(const Identification& id) {
  return {{"probes", id.probes},
          {"hits", id.hits},
          {"rank1", id.rank1},
          {"rank1_ci", {id.rank1_ci.lo, id.rank1_ci.hi}},
          {"cmc", id.cmc}};
}

ordered_json matcher_json(const EvalReport& report, const MatcherEval& m) {
  if (!m.error.empty()) {
    // The keys stay, as null, so that a reader needs no special case to find them.
    return {{"error", m.error},
            {"ms_per_match", nullptr},
            {"eer", nullptr},
            {"fnmr_at_fmr_0.001", nullptr},
            {"categories", ordered_json::object()}};
  }
  ordered_json categories = ordered_json::object();
  for (const std::string& c : detail::report_categories(report)) {
    const Identification* id = detail::find_category(m, c);
    if (id == nullptr) continue;
    ordered_json j = {{"label", category_label(c)}};
    j.update(identification_json(*id));
    categories[c] = std::move(j);
  }
  const Verification& v = m.verify;
  const double speedup = detail::speedup_vs_kdtree(report, m);
  return {{"error", nullptr},
          {"ms_per_match", m.ms_per_match},
          {"cpu_ms_per_match", m.cpu_ms_per_match},
          {"speedup_vs_kdtree", speedup > 0 ? ordered_json(speedup) : ordered_json(nullptr)},
          {"wall_s", m.wall_s},
          {"pairs", m.pairs},
          {"normalised", m.normalised},
          {"cohort_members", m.cohort_members},
          {"eer", v.eer},
          {"eer_threshold", v.eer_threshold},
          {"fnmr_at_fmr_0.01", v.fnmr_at_fmr_1e2},
          {"threshold_at_fmr_0.01", v.threshold_at_fmr_1e2},
          {"fnmr_at_fmr_0.001", v.fnmr_at_fmr_1e3},
          {"threshold_at_fmr_0.001", v.threshold_at_fmr_1e3},
          {"genuine", v.genuine},
          {"impostor", v.impostor},
          {"not_compared", v.not_compared},
          {"all", identification_json(m.all)},
          {"categories", std::move(categories)},
          {"calibrated", detail::calibrated_json(m)},
          {"open_set", report.non_mated_subjects.empty() ? ordered_json(nullptr)
                                                         : detail::open_set_json(m.open_set)},
          {"open_set_probe_normalised", report.non_mated_subjects.empty()
                                            ? ordered_json(nullptr)
                                            : detail::open_set_json(m.open_set_probe_norm)}};
}

}  // namespace

std::string report_json(const EvalReport& report) {
  ordered_json failed_probes = ordered_json::array();
  std::size_t fallback = 0, without_mate = 0, with_other_frames = 0, non_mated = 0;
  for (const ProbeOutcome& p : report.probes) {
    if (p.frames > 1) ++with_other_frames;
    if (!p.acquired) failed_probes.push_back({{"label", p.label}, {"landmarks", p.landmarks}});
    if (p.landmarks == "fallback") ++fallback;
    if (!p.has_mate) ++without_mate;
    if (p.non_mated) ++non_mated;
  }
  ordered_json stages = ordered_json::array();
  for (const StageTime& s : report.stages) {
    stages.push_back({{"stage", s.stage}, {"seconds", s.seconds}});
  }
  ordered_json matchers = ordered_json::object();
  for (const MatcherEval& m : report.matchers) matchers[m.name] = matcher_json(report, m);

  ordered_json j = {{"protocol", report.protocol},
                    {"dataset", report.dataset},
                    {"seed", report.has_seed ? ordered_json(report.seed) : ordered_json(nullptr)},
                    {"dataset_name", report.dataset_name},
                    {"version", report.version},
                    {"started_utc", report.started_utc},
                    {"device", report.device},
                    {"threads", report.threads},
                    {"weighting", report.weighting},
                    {"normalisation", report.normalisation},
                    {"gallery",
                     {{"scans", report.gallery_scans},
                      {"subjects", report.gallery_subjects.size()},
                      {"failed_to_enroll", report.failed_to_enroll}}},
                    {"probes",
                     {{"total", report.probes.size()},
                      {"failed_to_acquire", report.failed_to_acquire},
                      {"failures", std::move(failed_probes)},
                      {"fallback_landmarks", fallback},
                      {"without_mate", without_mate},
                      {"mean_points", report.probe_points},
                      {"with_other_frames", with_other_frames},
                      {"non_mated", non_mated}}},
                    {"stages", std::move(stages)},
                    {"matchers", std::move(matchers)}};
  if (!report.scale.empty()) {
    nlohmann::ordered_json scale = nlohmann::ordered_json::array();
    for (const ScaleRow& r : report.scale) {
      scale.push_back({{"matcher", r.matcher},
                       {"gallery_size", r.gallery_size},
                       {"probes", r.id.probes},
                       {"hits", r.id.hits},
                       {"rank1", r.id.rank1},
                       {"rank1_ci", {r.id.rank1_ci.lo, r.id.rank1_ci.hi}},
                       {"ms_per_probe", r.ms_per_probe}});
    }
    j["scale"] = std::move(scale);
    j["distractor_templates"] = report.distractor_templates;
  }
  return j.dump(2);
}

}  // namespace mpuface::eval
