// 1:N identification and 1:1 verification over a loaded gallery: one batch of matches (one
// OpenCL launch for "adaptive"), ranked by score. Shared by the CLI, the bench harness and the
// library API / service.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "bake/template.hpp"
#include "identify/probe_norm.hpp"
#include "identify/score_norm.hpp"
#include "match/matcher.hpp"
#include "mpuface/defaults.hpp"
#include "mpuface/scan.hpp"

namespace mpuface {

// A gallery in memory, item i = template i (in the store's template id order). The items are
// the template ids; `templates` may be left empty by a caller that keeps the templates elsewhere
// (the Engine shares them between gallery versions) and prepares its matcher itself.
struct LoadedGallery {
  std::vector<Template> templates;
  std::vector<Scan> scans;  // registered scans, item order; empty unless loaded
  std::vector<std::string> subjects;
  std::vector<std::int64_t> template_ids;
  std::vector<std::string> sources;  // the enrolled scan's source name, item order
  std::string name;                  // where it came from (the store's path), for error messages
  std::size_t older_templates = 0;   // stored in an older template format (converted on load)
  // Score normalisation (score_norm.hpp): each item's statistics against the cohort (empty: none
  // stored), the cohort's scale, and the matcher the statistics were measured with; they apply
  // only to that matcher's scores (its CPU oracle counts as the same).
  std::vector<CohortStats> norms;
  CohortScale norm_scale;
  std::string norm_matcher;

  std::size_t size() const { return template_ids.size(); }
  std::vector<GalleryItem> items() const;  // scan pointers null when scans are not loaded
};

struct IdentifySettings {
  std::size_t top_k = 10;   // candidates returned (0 = all)
  bool per_subject = true;  // one candidate a subject: its best-scoring template
  IcpSettings icp;
  // Two-stage 1:N for large galleries (a cascade): every template is first scored with a sparse
  // probe (every k-th point, about screen_points of them, at most screen_iterations ICP
  // iterations); the `rerank` best templates of each probe are then matched with the full probe
  // from the identity, exactly as without the cascade (so a shortlisted template gets the very
  // result of a full match), and ranked ahead of the rest (which keep their screening
  // results, Candidate::refined false). Off (every template fully matched) when rerank is 0 or
  // the gallery has no more than rerank templates. Measured in docs/benchmarks.md.
  std::size_t rerank = kDefaultRerank;
  std::size_t screen_points = 400;
  int screen_iterations = 12;
  // Start the refinement from the screening's pose instead. Measured: fewer iterations but
  // slightly different optima, 3 more rank-1 misses of 366 on sfm3448 (docs/benchmarks.md).
  bool refine_from_screening_pose = false;
  // Candidates are ranked by the normalised score where the gallery has cohort statistics for
  // this matcher (LoadedGallery::norms), else by the raw score.
  ScoreNormSettings norm;
  // The open-set decision's score (probe_norm.hpp): the top candidate's normalised score
  // against the next candidates'. It decides whether a mate was found; it does not rank.
  ProbeNormSettings probe_norm;
};

// Whether statistics measured with `cohort_matcher` apply to scores of `matcher`.
bool norms_apply(const std::string& matcher, const std::string& cohort_matcher);

struct Candidate {
  std::size_t rank = 0;  // 1 = best
  std::string subject;
  std::int64_t template_id = 0;
  std::size_t item = 0;
  MatchResult result;
  double normalised_score = 0;  // result.score normalised (score_norm.hpp); the raw score if none
  bool refined = true;    // false: only the cascade's screening match was run (IdentifySettings)
  std::size_t frame = 0;  // which of the probe's frames gave `result` (0: the probe's own)
};

// One probe as matched: its scan in the canonical frame first, then the same probe in other
// frames where its frame was uncertain (PreparedProbe::frames). Every template keeps the result
// of the frame that scores best on it (the raw score; ties to the earlier frame), so a probe
// whose chosen frame was wrong still meets its mate in the right one.
using ProbeFrames = std::vector<const Scan*>;

// `matcher` must have been prepared with gallery.items(). Every pair starts from the identity:
// probe and templates are both in the canonical frame. Ranks by normalised score, higher first;
// ties by item index (a non-finite score ranks last). An empty gallery gives no candidates.
std::vector<Candidate> identify(const Matcher& matcher, const LoadedGallery& gallery,
                                const Scan& probe, const IdentifySettings& settings = {});

// Many probes against the whole gallery in ONE match_batch (one OpenCL launch for "adaptive"):
// element i is identify(matcher, gallery, *probes[i], settings).
std::vector<std::vector<Candidate>> identify_batch(const Matcher& matcher,
                                                   const LoadedGallery& gallery,
                                                   const std::vector<const Scan*>& probes,
                                                   const IdentifySettings& settings = {});
// The same with several frames a probe: every frame of every probe in the one batch (with the
// cascade, an item is shortlisted by its best frame's screening and then matched in every frame).
std::vector<std::vector<Candidate>> identify_batch_frames(const Matcher& matcher,
                                                          const LoadedGallery& gallery,
                                                          const std::vector<ProbeFrames>& probes,
                                                          const IdentifySettings& settings = {});
std::vector<Candidate> identify(const Matcher& matcher, const LoadedGallery& gallery,
                                const ProbeFrames& probe, const IdentifySettings& settings = {});

struct Verification {
  std::string subject;
  bool accepted = false;  // best raw score of the subject's templates >= threshold
  double threshold = 0;
  Candidate best;  // rank 0 (not ranked against other subjects)
};

// Matches the probe against the subject's templates only (one batch). Error(kUsage) naming the
// subject and the gallery for an unknown subject. The decision is on the raw score (the
// threshold's scale); best.normalised_score is reported beside it.
Verification verify(const Matcher& matcher, const LoadedGallery& gallery, const Scan& probe,
                    const std::string& subject, double threshold, const IcpSettings& icp = {},
                    const ScoreNormSettings& norm = {});
// ... with every frame of the probe (ProbeFrames), each template keeping its best frame.
Verification verify(const Matcher& matcher, const LoadedGallery& gallery, const ProbeFrames& probe,
                    const std::string& subject, double threshold, const IcpSettings& icp = {},
                    const ScoreNormSettings& norm = {});

}  // namespace mpuface
