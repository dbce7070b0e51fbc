// The duplicate-identity check at enrollment: a subject new to the gallery whose capture matches
// another subject's template at or above the verify threshold is most likely the same person
// under a second id (or a mislabelled scan). Reported, not refused: twins and look-alikes exist.
#pragma once

#include <set>
#include <string>
#include <vector>

#include "enroll/enroll_batch.hpp"
#include "mpuface/defaults.hpp"

namespace mpuface {

struct DuplicateIdentity {
  std::string subject;              // the new subject
  std::int64_t template_id = 0;     // its template that matched
  std::string matches;              // the other subject
  std::int64_t other_template = 0;  // the other subject's best template
  double score = 0;
};

struct DuplicateCheckSettings {
  double threshold = kDefaultVerifyThreshold;  // score at or above which a pair is reported
  std::string matcher = "adaptive";
  std::string device;  // OpenCL device spec (cl::select_device); empty = the default
};

// Each template of `report` whose subject is not in `existing` (the subjects before the batch)
// identified against every template of the other subjects now in `store` (one batch for each
// new template). Nothing to do (no query of the store) when no new subject was enrolled.
std::vector<DuplicateIdentity> find_duplicate_identities(const GalleryStore& store,
                                                         const EnrollBatchReport& report,
                                                         const std::set<std::string>& existing,
                                                         const DuplicateCheckSettings& s = {});

}  // namespace mpuface
