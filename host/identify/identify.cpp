// Identification: the probe against gallery items in one match_batch, then ranking by
// match_score (verification is in verify.cpp). The score is Ben Amor et al.'s ranking criterion
// (ICPR 2006, Sect. 4: the final residual of the trimmed alignment) weighted by the overlap; see
// score.cpp. Everything here is ordering and bookkeeping; the matching is the matcher's.
#include "identify/identify.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "identify/identify_detail.hpp"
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

using namespace identify_detail;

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
    out[p] = rank_candidates(best[p].candidates(gallery, norm), settings);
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

}  // namespace mpuface
