// Verification: the probe against the claimed subject's templates only, in one match_batch; the
// decision is on the best raw score (identify.cpp has the ranking and its conventions).
#include <cmath>
#include <set>
#include <string>
#include <utility>

#include "identify/identify.hpp"
#include "identify/identify_detail.hpp"
#include "mpuface/error.hpp"

namespace mpuface {

using namespace identify_detail;

Verification verify(const Matcher& matcher, const LoadedGallery& gallery, const Scan& probe,
                    const std::string& subject, double threshold, const IcpSettings& icp,
                    const ScoreNormSettings& norm_settings) {
  return verify(matcher, gallery, ProbeFrames{&probe}, subject, threshold, icp, norm_settings);
}

Verification verify(const Matcher& matcher, const LoadedGallery& gallery, const ProbeFrames& probe,
                    const std::string& subject, double threshold, const IcpSettings& icp,
                    const ScoreNormSettings& norm_settings) {
  check_gallery(gallery);
  const FlatFrames flat = flatten({probe});
  std::vector<MatchPair> pairs;
  for (std::size_t f = 0; f < flat.scans.size(); ++f) {
    for (std::size_t i = 0; i < gallery.size(); ++i) {
      if (gallery.subjects[i] == subject) pairs.push_back({f, i, Eigen::Isometry3d::Identity()});
    }
  }
  if (pairs.empty()) {
    const std::set<std::string> known(gallery.subjects.begin(), gallery.subjects.end());
    throw Error(ErrorKind::kUsage, gallery.name + ": no subject '" + subject + "' (" +
                                       std::to_string(known.size()) + " subjects enrolled)");
  }
  std::vector<MatchResult> results = run_batch(matcher, flat.scans, pairs, icp);
  const ScoreNormSettings* norm =
      normalises(matcher, gallery, norm_settings) ? &norm_settings : nullptr;
  BestFrames best(gallery.size());
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    best.offer(pairs[k].item, pairs[k].probe, std::move(results[k]));
  }
  std::vector<Candidate> cs = best.candidates(gallery, norm);
  sort_candidates(cs);
  Verification v;
  v.subject = subject;
  v.threshold = threshold;
  v.best = std::move(cs.front());
  v.accepted = std::isfinite(v.best.result.score) && v.best.result.score >= threshold;
  return v;
}

}  // namespace mpuface
