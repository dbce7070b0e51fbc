// The protocol of an evaluation (eval.hpp): which scans are enrolled and which are probes,
// from a manifest (its roles, or the gallery category) or from GavabDB file names.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "enroll/enroll_batch.hpp"
#include "eval/side_by_side.hpp"

namespace mpuface::eval {

struct Protocol {
  std::string description;  // in words, for the report
  std::vector<EnrollJob> gallery;
  std::vector<ProbeJob> probes;
  bool from_manifest = false;  // false: GavabDB file names
  bool manifest_roles = false;
};

// DIR/manifest.csv when present, else every caraN_<category>.<ext> file of DIR. With
// `use_roles` and a manifest whose rows say "gallery" and "probe", the roles decide; otherwise
// gallery = the gallery_category scan of each subject (the first one) and probes = the other
// scans of the probe categories (all when empty). Error(kUsage) naming DIR when it has neither
// a manifest nor GavabDB-named scans, or when the gallery or the probes come out empty.
// `require_probes` false: a gallery-only folder (distractors) is fine.
Protocol make_protocol(const std::filesystem::path& dir, const std::string& gallery_category,
                       const std::vector<std::string>& probe_categories, bool use_roles,
                       bool require_probes = true);

}  // namespace mpuface::eval
