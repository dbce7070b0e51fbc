// The cohort of the score normalisation (cohort.hpp).
#include "enroll/cohort.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <set>

#include "enroll/calibrate.hpp"
#include "face/crop.hpp"
#include "geometry/preprocess.hpp"
#include "identify/identify.hpp"
#include "mpuface/error.hpp"

namespace mpuface {

Scan cohort_probe(const Scan& registered, float spacing_mm) {
  Scan crop = crop_upper_face(registered, Eigen::Isometry3d::Identity());
  if (spacing_mm > 0 && !crop.empty()) crop = resample_uniform(crop, spacing_mm);
  return crop;
}

std::vector<CohortMember> cohort_members(const std::vector<std::string>& subjects,
                                         const std::function<Scan(std::size_t)>& registered,
                                         std::size_t max_subjects, float spacing_mm) {
  std::vector<CohortMember> members;
  std::set<std::string> seen;
  for (std::size_t i = 0; i < subjects.size() && members.size() < max_subjects; ++i) {
    if (!seen.insert(subjects[i]).second) continue;
    Scan probe = cohort_probe(registered(i), spacing_mm);
    if (probe.points.empty()) continue;  // nothing in the crop: not a usable member
    members.push_back({subjects[i], std::move(probe)});
  }
  return members;
}

std::vector<double> cohort_scores(const Matcher& matcher,
                                  const std::vector<std::string>& item_subjects,
                                  const std::vector<CohortMember>& members, const IcpSettings& icp,
                                  const std::function<void(std::size_t, std::size_t)>& progress) {
  const std::size_t n = item_subjects.size();
  std::vector<double> out(members.size() * n, std::numeric_limits<double>::quiet_NaN());
  // Chunks of about 2,000 pairs: one OpenCL launch each, and a progress step.
  const std::size_t chunk = std::max<std::size_t>(1, 2000 / std::max<std::size_t>(n, 1));
  if (progress) progress(0, members.size());
  for (std::size_t first = 0; first < members.size(); first += chunk) {
    const std::size_t last = std::min(members.size(), first + chunk);
    std::vector<const Scan*> probes;
    std::vector<MatchPair> pairs;
    for (std::size_t m = first; m < last; ++m) {
      probes.push_back(&members[m].probe);
      for (std::size_t i = 0; i < n; ++i) {
        if (item_subjects[i] == members[m].subject) continue;  // a genuine pair
        pairs.push_back({m - first, i, Eigen::Isometry3d::Identity()});
      }
    }
    if (!pairs.empty()) {
      const std::vector<MatchResult> results = matcher.match_batch(probes, pairs, icp);
      for (std::size_t k = 0; k < pairs.size(); ++k) {
        out[(first + pairs[k].probe) * n + pairs[k].item] = results[k].score;
      }
    }
    if (progress) progress(last, members.size());
  }
  return out;
}

std::vector<CohortStats> cohort_statistics(const std::vector<double>& scores, std::size_t members,
                                           std::size_t items) {
  std::vector<CohortStats> out;
  out.reserve(items);
  std::vector<double> column;
  for (std::size_t i = 0; i < items; ++i) {
    column.clear();
    for (std::size_t m = 0; m < members; ++m) {
      if (!std::isnan(scores[m * items + i])) column.push_back(scores[m * items + i]);
    }
    out.push_back(cohort_stats(column));
  }
  return out;
}

std::vector<CohortStats> cohort_statistics(
    const Matcher& matcher, const std::vector<std::string>& item_subjects,
    const std::vector<CohortMember>& members, const IcpSettings& icp,
    const std::function<void(std::size_t, std::size_t)>& progress) {
  return cohort_statistics(cohort_scores(matcher, item_subjects, members, icp, progress),
                           members.size(), item_subjects.size());
}

CohortBuild build_cohort(GalleryStore& store, const CohortSettings& settings,
                         const std::function<void(std::size_t, std::size_t)>& progress) {
  check_targets(settings.targets);  // before anything is written
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<GalleryStore::Loaded> loaded = store.load_templates();
  // Members: each subject's first template's scan, subjects in the order of their first
  // template (enrollment order), at most max_subjects of them.
  std::vector<std::string> subjects;
  for (const GalleryStore::Loaded& l : loaded) subjects.push_back(l.row.subject);
  const std::vector<CohortMember> members = cohort_members(
      subjects, [&](std::size_t i) { return store.load_scan(loaded[i].row.id); },
      settings.max_subjects, settings.probe_spacing_mm);
  CohortBuild out;
  if (members.size() < 2) {
    store.clear_cohort();
    out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return out;
  }
  std::vector<GalleryItem> items;
  for (const GalleryStore::Loaded& l : loaded) items.push_back({&l.tmpl, nullptr});
  std::unique_ptr<Matcher> matcher = make_matcher(settings.matcher, settings.options);
  matcher->prepare(items);
  const std::vector<double> scores =
      cohort_scores(*matcher, subjects, members, settings.icp, progress);
  const std::vector<CohortStats> stats = cohort_statistics(scores, members.size(), subjects.size());
  std::vector<std::pair<std::int64_t, CohortStats>> norms;
  for (std::size_t i = 0; i < loaded.size(); ++i) {
    norms.emplace_back(loaded[i].row.id, stats[i]);
    out.pairs += stats[i].members;
  }
  out.scale = cohort_scale(stats);
  store.set_cohort(members, norms, out.scale, matcher->name());
  // The thresholds from the same matches, normalised as identification will normalise them
  // (a template with too few impostors keeps its raw score there too).
  std::vector<std::string> member_subjects;
  for (const CohortMember& m : members) member_subjects.push_back(m.subject);
  out.calibration = calibrate_thresholds(scores, member_subjects, subjects, stats, out.scale,
                                         settings.norm, settings.targets, settings.probe_norm);
  out.calibration.matcher = matcher->name();
  // A threshold every score passes (no finite impostor score to set it on) is no calibration:
  // the gallery keeps the uncalibrated default.
  if (std::isfinite(out.calibration.verify_threshold) &&
      std::isfinite(out.calibration.identify_threshold)) {
    store.set_calibration(out.calibration);
  }
  out.members = members.size();
  out.templates = loaded.size();
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

CohortScorer::CohortScorer(const GalleryStore& store, const MatcherOptions& options,
                           const IcpSettings& icp)
    : options_(options), icp_(icp) {
  const CohortInfo info = store.cohort_info();
  if (!info.scale.valid() || info.matcher.empty()) return;
  matcher_ = norms_apply(info.matcher, "adaptive") ? "adaptive-cpu" : info.matcher;
  members_ = store.load_cohort();
}

std::optional<CohortStats> CohortScorer::stats(const Template& tmpl,
                                               const std::string& subject) const {
  if (!active()) return std::nullopt;
  std::unique_ptr<Matcher> m = make_matcher(matcher_, options_);
  m->prepare({{&tmpl, nullptr}});
  return cohort_statistics(*m, {subject}, members_, icp_).front();
}

}  // namespace mpuface
