// The score normalisation's cohort (identify/score_norm.hpp): a fixed set of impostor probes,
// one enrolled scan each of up to a few hundred subjects, and every template's score statistics
// against the members of other subjects. Building it costs templates x members matches; each
// later enrollment costs one cohort's worth (members matches), not the gallery's.
#pragma once

#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "enroll/calibrate.hpp"
#include "identify/score_norm.hpp"
#include "match/matcher.hpp"
#include "mpuface/scan.hpp"
#include "registration/icp.hpp"
#include "store/gallery_store.hpp"

namespace mpuface {

struct CohortSettings {
  std::size_t max_subjects = 300;  // members: the first this many subjects (by enrollment order)
  float probe_spacing_mm = 2.0f;   // the probes' resampling (ProbeSettings::spacing_mm)
  std::string matcher = "adaptive";
  MatcherOptions options;
  IcpSettings icp;  // as identification matches (IdentifySettings::icp)
  ScoreNormSettings norm;
  ProbeNormSettings probe_norm;  // the identification decision's (IdentifySettings::probe_norm)
  CalibrationTargets targets;    // the decision thresholds measured on the same matches
};

// A member's probe from its enrolled scan: the registered scan (canonical frame) cut to the
// probes' upper-face crop and resampled, as prepare_probe hands a probe over.
Scan cohort_probe(const Scan& registered, float spacing_mm);

// The members of a gallery's cohort: for each subject in item order (`subjects`), its first
// item's registered scan (`registered(item)`, read only for the items chosen) as a probe, at
// most max_subjects of them; a scan whose crop is empty is no member.
std::vector<CohortMember> cohort_members(const std::vector<std::string>& subjects,
                                         const std::function<Scan(std::size_t)>& registered,
                                         std::size_t max_subjects, float spacing_mm);

// The raw scores of every member against every item of `matcher` (prepared on items with these
// subjects) whose subject differs from the member's: members x items, row-major, NaN for the
// genuine pairs (not matched). `progress(done, total)` after each chunk of members.
std::vector<double> cohort_scores(
    const Matcher& matcher, const std::vector<std::string>& item_subjects,
    const std::vector<CohortMember>& members, const IcpSettings& icp,
    const std::function<void(std::size_t, std::size_t)>& progress = {});
// Each item's statistics over its column of those scores (NaNs left out).
std::vector<CohortStats> cohort_statistics(const std::vector<double>& scores, std::size_t members,
                                           std::size_t items);

// The statistics of each item against the members whose subject differs from the item's
// (cohort_scores, then cohort_statistics).
std::vector<CohortStats> cohort_statistics(
    const Matcher& matcher, const std::vector<std::string>& item_subjects,
    const std::vector<CohortMember>& members, const IcpSettings& icp,
    const std::function<void(std::size_t, std::size_t)>& progress = {});

struct CohortBuild {
  std::size_t members = 0, templates = 0, pairs = 0;
  CohortScale scale;
  GalleryCalibration calibration;  // stored beside the cohort (calibrate.hpp)
  double seconds = 0;
};

// Replaces the store's cohort: members from the registered scans, statistics for every template,
// the scale; one transaction at the end. Then the decision thresholds measured on the same
// matches (calibrate.hpp). A gallery with fewer than two subjects gets neither.
CohortBuild build_cohort(GalleryStore& store, const CohortSettings& settings,
                         const std::function<void(std::size_t, std::size_t)>& progress = {});

// New templates' statistics against a store's cohort (for GalleryStore::enroll), measured with
// the matcher the cohort was built with, whichever matcher enrolls (the adaptive matcher's by
// its CPU oracle: the same scores, no device program for a one-template gallery). The members
// are read once, when it is made.
class CohortScorer {
 public:
  CohortScorer(const GalleryStore& store, const MatcherOptions& options, const IcpSettings& icp);
  bool active() const { return !members_.empty(); }  // the store has a usable cohort
  // Nullopt when not active.
  std::optional<CohortStats> stats(const Template& tmpl, const std::string& subject) const;

 private:
  std::vector<CohortMember> members_;
  std::string matcher_;
  MatcherOptions options_;
  IcpSettings icp_;
};

}  // namespace mpuface
