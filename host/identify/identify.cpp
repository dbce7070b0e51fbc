// Identification and verification: the probe against gallery items in one
// match_batch, then ranking by match_score. The score is Ben Amor et al.'s ranking criterion
// (ICPR 2006, Sect. 4: the final residual of the trimmed alignment) weighted by the overlap; see
// score.cpp. Everything here is ordering and bookkeeping; the matching is the matcher's.
#include "identify/identify.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <string>

#include "geometry/preprocess.hpp"
#include "mpuface/error.hpp"

namespace mpuface {

std::vector<GalleryItem> LoadedGallery::items() const {
  std::vector<GalleryItem> out(templates.size());
  for (std::size_t i = 0; i < templates.size(); ++i) {
    out[i].tmpl = &templates[i];
    if (i < scans.size()) out[i].scan = &scans[i];
  }
  return out;
}

namespace {

// Sort key: a NaN or infinite score (a broken matcher) must not break the strict weak order.
double rank_key(double score) {
  return std::isfinite(score) ? score : -std::numeric_limits<double>::infinity();
}

// Whether the gallery's statistics normalise this matcher's scores.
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

// Refined (fully matched) candidates first, then higher score first; equal scores by item
// index, so the order is total and reproducible.
void sort_candidates(std::vector<Candidate>& cs) {
  std::sort(cs.begin(), cs.end(), [](const Candidate& a, const Candidate& b) {
    if (a.refined != b.refined) return a.refined;
    const double ka = rank_key(a.normalised_score), kb = rank_key(b.normalised_score);
    if (ka != kb) return ka > kb;
    return a.item < b.item;
  });
}

// Sorted candidates -> per-subject best (the first of each subject in sorted order), top_k cut,
// ranks 1..k.
std::vector<Candidate> rank(std::vector<Candidate> cs, const IdentifySettings& settings) {
  sort_candidates(cs);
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

// The cascade's first stage: each probe's sparse version against every item, in one batch.
// Returns the screening results, probe-major (probe p, item i at p * n + i).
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

}  // namespace

bool norms_apply(const std::string& matcher, const std::string& cohort_matcher) {
  const auto family = [](std::string name) {
    const std::string cpu = "-cpu";
    if (name.size() > cpu.size() && name.compare(name.size() - cpu.size(), cpu.size(), cpu) == 0) {
      name.resize(name.size() - cpu.size());
    }
    return name;
  };
  return !cohort_matcher.empty() && family(matcher) == family(cohort_matcher);
}

std::vector<std::vector<Candidate>> identify_batch(const Matcher& matcher,
                                                   const LoadedGallery& gallery,
                                                   const std::vector<const Scan*>& probes,
                                                   const IdentifySettings& settings) {
  check_gallery(gallery);
  const std::size_t n = gallery.size();
  const bool cascade = settings.rerank > 0 && n > settings.rerank;
  // Probe-major pairs, each from the identity (both sides are in the canonical frame), or, with
  // the cascade, the screening's best items (from the identity too, unless asked otherwise).
  std::vector<MatchResult> screened;
  std::vector<MatchPair> pairs;
  if (cascade) {
    screened = screen(matcher, probes, n, settings);
    for (std::size_t p = 0; p < probes.size(); ++p) {
      std::vector<std::size_t> order(n);
      for (std::size_t i = 0; i < n; ++i) order[i] = i;
      const MatchResult* r = screened.data() + p * n;
      std::partial_sort(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(settings.rerank),
                        order.end(), [r](std::size_t a, std::size_t b) {
                          const double ka = rank_key(r[a].score), kb = rank_key(r[b].score);
                          return ka != kb ? ka > kb : a < b;
                        });
      for (std::size_t k = 0; k < settings.rerank; ++k) {
        pairs.push_back({p, order[k],
                         settings.refine_from_screening_pose ? r[order[k]].pose
                                                             : Eigen::Isometry3d::Identity()});
      }
    }
  } else {
    pairs.reserve(probes.size() * n);
    for (std::size_t p = 0; p < probes.size(); ++p) {
      for (std::size_t i = 0; i < n; ++i) pairs.push_back({p, i, Eigen::Isometry3d::Identity()});
    }
  }
  std::vector<MatchResult> results = run_batch(matcher, probes, pairs, settings.icp);
  const ScoreNormSettings* norm =
      normalises(matcher, gallery, settings.norm) ? &settings.norm : nullptr;
  std::vector<std::vector<Candidate>> out(probes.size());
  std::vector<std::vector<Candidate>> per_probe(probes.size());
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    per_probe[pairs[k].probe].push_back(
        make_candidate(gallery, pairs[k].item, std::move(results[k]), norm));
  }
  for (std::size_t p = 0; p < probes.size(); ++p) {
    std::vector<Candidate>& cs = per_probe[p];
    if (cascade) {
      std::vector<bool> done(n, false);
      for (const Candidate& c : cs) done[c.item] = true;
      for (std::size_t i = 0; i < n; ++i) {
        if (done[i]) continue;
        Candidate c = make_candidate(gallery, i, std::move(screened[p * n + i]), norm);
        c.refined = false;
        cs.push_back(std::move(c));
      }
    }
    out[p] = rank(std::move(cs), settings);
  }
  return out;
}

std::vector<Candidate> identify(const Matcher& matcher, const LoadedGallery& gallery,
                                const Scan& probe, const IdentifySettings& settings) {
  return std::move(identify_batch(matcher, gallery, {&probe}, settings).front());
}

Verification verify(const Matcher& matcher, const LoadedGallery& gallery, const Scan& probe,
                    const std::string& subject, double threshold, const IcpSettings& icp,
                    const ScoreNormSettings& norm_settings) {
  check_gallery(gallery);
  std::vector<MatchPair> pairs;
  for (std::size_t i = 0; i < gallery.size(); ++i) {
    if (gallery.subjects[i] == subject) pairs.push_back({0, i, Eigen::Isometry3d::Identity()});
  }
  if (pairs.empty()) {
    const std::set<std::string> known(gallery.subjects.begin(), gallery.subjects.end());
    throw Error(ErrorKind::kUsage, gallery.name + ": no subject '" + subject + "' (" +
                                       std::to_string(known.size()) + " subjects enrolled)");
  }
  std::vector<MatchResult> results = run_batch(matcher, {&probe}, pairs, icp);
  const ScoreNormSettings* norm =
      normalises(matcher, gallery, norm_settings) ? &norm_settings : nullptr;
  std::vector<Candidate> cs;
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    cs.push_back(make_candidate(gallery, pairs[k].item, std::move(results[k]), norm));
  }
  sort_candidates(cs);
  Verification v;
  v.subject = subject;
  v.threshold = threshold;
  v.best = std::move(cs.front());
  v.accepted = std::isfinite(v.best.result.score) && v.best.result.score >= threshold;
  return v;
}

}  // namespace mpuface
