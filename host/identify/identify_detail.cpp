#include "identify/identify_detail.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <string>
#include <utility>

#include "geometry/preprocess.hpp"
#include "mpuface/error.hpp"

namespace mpuface::identify_detail {

double rank_key(double score) {
  return std::isfinite(score) ? score : -std::numeric_limits<double>::infinity();
}

bool normalises(const Matcher& matcher, const LoadedGallery& gallery,
                const ScoreNormSettings& norm) {
  return norm.enabled && gallery.norms.size() == gallery.size() && gallery.norm_scale.valid() &&
         norms_apply(matcher.name(), gallery.norm_matcher);
}

Candidate make_candidate(const LoadedGallery& gallery, std::size_t item, MatchResult result,
                         const ScoreNormSettings* norm) {
  Candidate c;
  c.subject = gallery.subjects.at(item);
  c.template_id = gallery.template_ids.at(item);
  c.item = item;
  c.result = std::move(result);
  c.normalised_score =
      norm ? normalise_score(c.result.score, gallery.norms[item], gallery.norm_scale, *norm)
           : c.result.score;
  return c;
}

void sort_candidates(std::vector<Candidate>& cs, Ties ties) {
  std::sort(cs.begin(), cs.end(), [ties](const Candidate& a, const Candidate& b) {
    if (a.refined != b.refined) return a.refined;
    const double ka = rank_key(a.normalised_score), kb = rank_key(b.normalised_score);
    if (ka != kb) return ka > kb;
    return ties == Ties::kItem ? a.item < b.item : a.template_id < b.template_id;
  });
}

std::vector<Candidate> rank_candidates(std::vector<Candidate> cs, const IdentifySettings& settings,
                                       Ties ties) {
  sort_candidates(cs, ties);
  if (settings.per_subject) {
    std::set<std::string> seen;
    std::vector<Candidate> best;
    for (Candidate& c : cs) {
      if (seen.insert(c.subject).second) best.push_back(std::move(c));
    }
    cs = std::move(best);
  }
  if (settings.top_k > 0 && cs.size() > settings.top_k) cs.resize(settings.top_k);
  for (std::size_t i = 0; i < cs.size(); ++i) cs[i].rank = i + 1;
  return cs;
}

void check_gallery(const LoadedGallery& gallery) {
  if (gallery.subjects.size() != gallery.size() ||
      (!gallery.templates.empty() && gallery.templates.size() != gallery.size())) {
    throw Error(ErrorKind::kInternal,
                "gallery '" + gallery.name + "': " + std::to_string(gallery.size()) +
                    " template ids but " + std::to_string(gallery.subjects.size()) +
                    " subjects and " + std::to_string(gallery.templates.size()) + " templates");
  }
}

std::vector<MatchResult> run_batch(const Matcher& matcher, const std::vector<const Scan*>& probes,
                                   const std::vector<MatchPair>& pairs, const IcpSettings& icp) {
  if (pairs.empty()) return {};
  std::vector<MatchResult> results = matcher.match_batch(probes, pairs, icp);
  if (results.size() != pairs.size()) {
    throw Error(ErrorKind::kInternal, matcher.name() + ": match_batch returned " +
                                          std::to_string(results.size()) + " results for " +
                                          std::to_string(pairs.size()) + " pairs");
  }
  return results;
}

std::vector<MatchResult> screen(const Matcher& matcher, const std::vector<const Scan*>& probes,
                                std::size_t n, const IdentifySettings& settings) {
  std::vector<Scan> sparse;
  sparse.reserve(probes.size());
  for (const Scan* p : probes) sparse.push_back(subsample_stride(*p, settings.screen_points));
  std::vector<const Scan*> sparse_ptrs;
  for (const Scan& p : sparse) sparse_ptrs.push_back(&p);
  IcpSettings icp = settings.icp;
  icp.max_iterations = std::min(icp.max_iterations, std::max(settings.screen_iterations, 1));
  std::vector<MatchPair> pairs;
  pairs.reserve(probes.size() * n);
  for (std::size_t p = 0; p < probes.size(); ++p) {
    for (std::size_t i = 0; i < n; ++i) pairs.push_back({p, i, Eigen::Isometry3d::Identity()});
  }
  return run_batch(matcher, sparse_ptrs, pairs, icp);
}

FlatFrames flatten(const std::vector<ProbeFrames>& probes) {
  FlatFrames flat;
  flat.first.push_back(0);
  for (std::size_t p = 0; p < probes.size(); ++p) {
    if (probes[p].empty()) {
      throw Error(ErrorKind::kInternal, "identify: probe " + std::to_string(p) + " has no frame");
    }
    for (const Scan* s : probes[p]) {
      flat.scans.push_back(s);
      flat.owner.push_back(p);
    }
    flat.first.push_back(flat.scans.size());
  }
  return flat;
}

void BestFrames::offer(std::size_t item, std::size_t frame, MatchResult r) {
  take(item, frame, std::move(r), kRefined);
}

void BestFrames::offer_screened(std::size_t item, std::size_t frame, const MatchResult& r) {
  take(item, frame, r, kScreened);
}

std::vector<Candidate> BestFrames::candidates(const LoadedGallery& gallery,
                                              const ScoreNormSettings* norm) {
  std::vector<Candidate> cs;
  for (std::size_t i = 0; i < results_.size(); ++i) {
    if (state_[i] == kNone) continue;
    Candidate c = make_candidate(gallery, i, std::move(results_[i]), norm);
    c.refined = state_[i] == kRefined;
    c.frame = frame_[i];
    cs.push_back(std::move(c));
  }
  return cs;
}

void BestFrames::take(std::size_t item, std::size_t frame, MatchResult r, State state) {
  if (state_[item] > state) return;
  if (state_[item] == state && !(rank_key(r.score) > rank_key(results_[item].score))) return;
  results_[item] = std::move(r);
  frame_[item] = frame;
  state_[item] = state;
}

}  // namespace mpuface::identify_detail
