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

// Every frame of every probe in one list: probe p owns frames first[p] .. first[p + 1] - 1.
struct FlatFrames {
  std::vector<const Scan*> scans;
  std::vector<std::size_t> owner, first;
};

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

// One probe's best result on each item over its frames: the fully matched ones first (a
// screening result only stands in for an item no frame matched fully), then the higher raw
// score, ties to the earlier frame (frames are offered in order).
class BestFrames {
 public:
  explicit BestFrames(std::size_t n) : results_(n), frame_(n, 0), state_(n, kNone) {}
  void offer(std::size_t item, std::size_t frame, MatchResult r) {
    take(item, frame, std::move(r), kRefined);
  }
  void offer_screened(std::size_t item, std::size_t frame, const MatchResult& r) {
    take(item, frame, r, kScreened);
  }
  bool refined(std::size_t item) const { return state_[item] == kRefined; }
  std::vector<Candidate> candidates(const LoadedGallery& gallery, const ScoreNormSettings* norm) {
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

 private:
  enum State : unsigned char { kNone, kScreened, kRefined };
  void take(std::size_t item, std::size_t frame, MatchResult r, State state) {
    if (state_[item] > state) return;
    if (state_[item] == state && !(rank_key(r.score) > rank_key(results_[item].score))) return;
    results_[item] = std::move(r);
    frame_[item] = frame;
    state_[item] = state;
  }
  std::vector<MatchResult> results_;
  std::vector<std::size_t> frame_;
  std::vector<State> state_;
};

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
  std::vector<ProbeFrames> one_frame;
  one_frame.reserve(probes.size());
  for (const Scan* p : probes) one_frame.push_back({p});
  return identify_batch_frames(matcher, gallery, one_frame, settings);
}

std::vector<std::vector<Candidate>> identify_batch_frames(const Matcher& matcher,
                                                          const LoadedGallery& gallery,
                                                          const std::vector<ProbeFrames>& probes,
                                                          const IdentifySettings& settings) {
  check_gallery(gallery);
  const std::size_t n = gallery.size();
  const bool cascade = settings.rerank > 0 && n > settings.rerank;
  const FlatFrames flat = flatten(probes);
  // Frame-major pairs, each from the identity (both sides are in the canonical frame), or, with
  // the cascade, the items each probe's best frame screened best, in every frame of the probe.
  std::vector<MatchResult> screened;
  std::vector<MatchPair> pairs;
  if (cascade) {
    screened = screen(matcher, flat.scans, n, settings);
    for (std::size_t p = 0; p < probes.size(); ++p) {
      std::vector<double> key(n, -std::numeric_limits<double>::infinity());
      for (std::size_t f = flat.first[p]; f < flat.first[p + 1]; ++f) {
        for (std::size_t i = 0; i < n; ++i)
          key[i] = std::max(key[i], rank_key(screened[f * n + i].score));
      }
      std::vector<std::size_t> order(n);
      for (std::size_t i = 0; i < n; ++i) order[i] = i;
      std::partial_sort(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(settings.rerank),
                        order.end(), [&key](std::size_t a, std::size_t b) {
                          return key[a] != key[b] ? key[a] > key[b] : a < b;
                        });
      for (std::size_t f = flat.first[p]; f < flat.first[p + 1]; ++f) {
        for (std::size_t k = 0; k < settings.rerank; ++k) {
          const std::size_t i = order[k];
          pairs.push_back({f, i,
                           settings.refine_from_screening_pose ? screened[f * n + i].pose
                                                               : Eigen::Isometry3d::Identity()});
        }
      }
    }
  } else {
    pairs.reserve(flat.scans.size() * n);
    for (std::size_t f = 0; f < flat.scans.size(); ++f) {
      for (std::size_t i = 0; i < n; ++i) pairs.push_back({f, i, Eigen::Isometry3d::Identity()});
    }
  }
  std::vector<MatchResult> results = run_batch(matcher, flat.scans, pairs, settings.icp);
  const ScoreNormSettings* norm =
      normalises(matcher, gallery, settings.norm) ? &settings.norm : nullptr;
  std::vector<BestFrames> best(probes.size(), BestFrames(n));
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const std::size_t f = pairs[k].probe;
    best[flat.owner[f]].offer(pairs[k].item, f - flat.first[flat.owner[f]], std::move(results[k]));
  }
  if (cascade) {
    for (std::size_t p = 0; p < probes.size(); ++p) {
      for (std::size_t f = flat.first[p]; f < flat.first[p + 1]; ++f) {
        for (std::size_t i = 0; i < n; ++i) {
          if (!best[p].refined(i))
            best[p].offer_screened(i, f - flat.first[p], screened[f * n + i]);
        }
      }
    }
  }
  std::vector<std::vector<Candidate>> out(probes.size());
  for (std::size_t p = 0; p < probes.size(); ++p) {
    out[p] = rank(best[p].candidates(gallery, norm), settings);
  }
  return out;
}

std::vector<Candidate> identify(const Matcher& matcher, const LoadedGallery& gallery,
                                const Scan& probe, const IdentifySettings& settings) {
  return identify(matcher, gallery, ProbeFrames{&probe}, settings);
}

std::vector<Candidate> identify(const Matcher& matcher, const LoadedGallery& gallery,
                                const ProbeFrames& probe, const IdentifySettings& settings) {
  return std::move(identify_batch_frames(matcher, gallery, {probe}, settings).front());
}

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
