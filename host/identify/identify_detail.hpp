// The bookkeeping that identification and verification share (identify.cpp, verify.cpp):
// candidates made from match results, their order, the checks, and a probe's frames
// (ProbeFrames) laid out flat for one batch, with the best frame kept for each item.
#pragma once

#include <cstddef>
#include <vector>

#include "identify/identify.hpp"

namespace mpuface::identify_detail {

// Sort key: a NaN or infinite score (a broken matcher) must not break the strict weak order.
double rank_key(double score);
// Whether the gallery's statistics normalise this matcher's scores.
bool normalises(const Matcher& matcher, const LoadedGallery& gallery,
                const ScoreNormSettings& norm);
// The candidate of `item` (norm null: normalised_score = the raw score).
Candidate make_candidate(const LoadedGallery& gallery, std::size_t item, MatchResult result,
                         const ScoreNormSettings* norm);
// Equal scores go to the lower item index (one gallery), or to the lower template id (a gallery
// split over shards: the whole gallery's item order, which is template id order).
enum class Ties { kItem, kTemplateId };
// Refined (fully matched) candidates first, then higher normalised score first; equal scores by
// `ties`, so the order is total and reproducible.
void sort_candidates(std::vector<Candidate>& cs, Ties ties = Ties::kItem);
// Sorted, then each subject's first (settings.per_subject), cut to settings.top_k, ranked 1..k.
std::vector<Candidate> rank_candidates(std::vector<Candidate> cs, const IdentifySettings& settings,
                                       Ties ties = Ties::kItem);
// Error(kInternal) when the gallery's lists disagree in length.
void check_gallery(const LoadedGallery& gallery);
// matcher.match_batch, Error(kInternal) when it returns the wrong number of results.
std::vector<MatchResult> run_batch(const Matcher& matcher, const std::vector<const Scan*>& probes,
                                   const std::vector<MatchPair>& pairs, const IcpSettings& icp);

// The cascade's first stage (IdentifySettings::rerank): each probe's sparse version (every k-th
// point, about screen_points) against items 0 .. n - 1 in one batch, at most screen_iterations;
// the results probe-major (probe p, item i at p * n + i).
std::vector<MatchResult> screen(const Matcher& matcher, const std::vector<const Scan*>& probes,
                                std::size_t n, const IdentifySettings& settings);

// Every frame of every probe in one list: probe p owns frames first[p] .. first[p + 1] - 1.
struct FlatFrames {
  std::vector<const Scan*> scans;
  std::vector<std::size_t> owner, first;
};
// Error(kInternal) for a probe without frames.
FlatFrames flatten(const std::vector<ProbeFrames>& probes);

// One probe's best result on each item over its frames: the fully matched ones first (a
// screening result only stands in for an item no frame matched fully), then the higher raw
// score, ties to the earlier frame (frames are offered in order).
class BestFrames {
 public:
  explicit BestFrames(std::size_t n) : results_(n), frame_(n, 0), state_(n, kNone) {}
  void offer(std::size_t item, std::size_t frame, MatchResult r);
  void offer_screened(std::size_t item, std::size_t frame, const MatchResult& r);
  bool refined(std::size_t item) const { return state_[item] == kRefined; }
  // The items that got a result, in item order.
  std::vector<Candidate> candidates(const LoadedGallery& gallery, const ScoreNormSettings* norm);

 private:
  enum State : unsigned char { kNone, kScreened, kRefined };
  void take(std::size_t item, std::size_t frame, MatchResult r, State state);
  std::vector<MatchResult> results_;
  std::vector<std::size_t> frame_;
  std::vector<State> state_;
};

}  // namespace mpuface::identify_detail
