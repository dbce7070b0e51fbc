// The harness's matcher list and its entry point on a dataset (side_by_side.hpp).
#include <omp.h>

#include <algorithm>
#include <set>

#include "eval/side_by_side.hpp"
#include "mpuface/error.hpp"

namespace mpuface {
namespace {

bool is_adaptive(const std::string& matcher) {
  return matcher.rfind("adaptive", 0) == 0;
}

}  // namespace

std::vector<MatcherRow> expand_matchers(const std::vector<std::string>& names,
                                        NormalChoice normal) {
  if (names.empty()) throw Error(ErrorKind::kUsage, "bench: no matchers given (--matchers)");
  const std::vector<std::string> known = matcher_names();
  std::vector<MatcherRow> rows;
  std::set<std::string> labels;
  auto add = [&](const std::string& base, CorrespondenceNormal n, bool tag) {
    MatcherRow r;
    r.matcher = base;
    r.normal = n;
    r.name = base;
    if (tag) r.name += n == CorrespondenceNormal::kProbeNormal ? "[probe]" : "[gradient]";
    if (labels.insert(r.name).second) rows.push_back(r);
  };
  for (const std::string& entry : names) {
    std::string base = entry, suffix;
    if (const std::size_t open = entry.find('['); open != std::string::npos) {
      base = entry.substr(0, open);
      suffix = entry.substr(open);
      if (suffix != "[probe]" && suffix != "[gradient]") {
        throw Error(ErrorKind::kUsage,
                    "bench: matcher '" + entry + "': the suffix must be [probe] or [gradient]");
      }
    }
    if (std::find(known.begin(), known.end(), base) == known.end()) {
      std::string list;
      for (const std::string& k : known) list += (list.empty() ? "" : ", ") + k;
      throw Error(ErrorKind::kUsage,
                  "bench: unknown matcher '" + entry + "' (known: " + list + ")");
    }
    if (!suffix.empty()) {
      add(base,
          suffix == "[probe]" ? CorrespondenceNormal::kProbeNormal
                              : CorrespondenceNormal::kSdfGradient,
          suffix == "[probe]");
    } else if (!is_adaptive(base) || normal == NormalChoice::kGradient) {
      add(base, CorrespondenceNormal::kSdfGradient, false);
    } else {
      if (normal == NormalChoice::kBoth) add(base, CorrespondenceNormal::kSdfGradient, false);
      add(base, CorrespondenceNormal::kProbeNormal, true);
    }
  }
  return rows;
}

SideBySideReport run_bench(const BenchRun& run, const BenchProgress& progress) {
  // Usage errors before the long parts.
  const std::vector<MatcherRow> rows = expand_matchers(run.side.matchers, run.side.normal);
  if (run.side.threads > 0) omp_set_num_threads(run.side.threads);
  BenchGallery gallery =
      load_bench_gallery(run.dataset, run.gallery_category, run.enroll, progress);
  const std::size_t n = run.side.gallery_size == 0
                            ? gallery.subjects.size()
                            : std::min(run.side.gallery_size, gallery.subjects.size());
  const std::vector<std::string> subjects(gallery.subjects.begin(), gallery.subjects.begin() + n);
  std::vector<BenchProbe> probes =
      load_bench_probes(run.dataset, run.probe_categories, subjects, run.probe, progress);
  // The raw captures for a raw-scan matcher (the naive peer), on the same probes.
  const auto raw = std::find_if(rows.begin(), rows.end(),
                                [](const MatcherRow& r) { return matcher_raw_scans(r.matcher); });
  if (raw != rows.end()) attach_raw_captures(raw->matcher, gallery, probes, progress);
  return run_side_by_side(gallery, probes, run.side, progress);
}

}  // namespace mpuface
