// `mpuface eval`: a dataset under a stated protocol, every matcher on all
// (probe, gallery template) pairs, and the error rates users judge a matcher by.
//
// Protocol: a manifest whose rows carry roles "gallery" / "probe" (and whose gallery rows do not
// all share the probe categories) is used as written; otherwise gallery = the gallery_category
// scan of each subject and probes = every other scan (GavabDB: frontal1 vs the rest).
// Failures are counted, never hidden: a gallery scan enrollment refuses is a failure to enroll
// (its subject's probes then have no mate: misses); a probe whose landmarks are not found is a
// failure to acquire (a NaN row: a miss at every rank, excluded from FMR/FNMR as ISO 19795-1
// does, and reported).
#pragma once

#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "eval/metrics.hpp"
#include "eval/open_set.hpp"
#include "eval/side_by_side.hpp"
#include "identify/score_norm.hpp"
#include "store/gallery_store.hpp"

namespace mpuface::eval {

// Probe categories in the paper's words (Hu & Liu Table 1; GavabDB suffixes), report order.
struct CategoryName {
  const char* category;
  const char* label;
};
inline constexpr CategoryName kCategoryNames[] = {
    {"frontal2", "neutral"},       {"arriba", "looking up"},     {"abajo", "looking down"},
    {"sonrisa", "smiling"},        {"gesto", "random gesture"},  {"risa", "laugh"},
    {"izquierda", "left profile"}, {"derecha", "right profile"}, {"izquierda45", "left 45 deg"},
    {"derecha45", "right 45 deg"}};
std::string category_label(const std::string& category);  // the category itself when unknown

struct EvalSettings {
  std::filesystem::path dataset;
  // Ours, our kd-tree baseline and the naive peer (what a point-cloud library user runs).
  std::vector<std::string> matchers = {"adaptive", "kdtree", "kdtree-centroid"};
  std::string gallery_category = "frontal1";  // default protocol only
  std::vector<std::string> probe_categories;  // empty = every non-gallery category present
  bool use_manifest_roles = true;  // false: gallery_category decides even when roles exist
  // The enrolled gallery (eval_gallery.db) and the prepared probes (bench_probes/), reused by
  // later runs with the same scans and settings; `mpuface eval` uses REPORT_DIR/cache unless
  // --cache says otherwise. Never the dataset folder: a user's data stays as it was.
  std::filesystem::path cache_dir;
  int threads = 2;
  std::string device;  // OpenCL device spec for "adaptive"
  IcpSettings icp;
  // Score normalisation of the adaptive matchers (identify/score_norm.hpp): the cohort is the
  // gallery's own enrolled scans (at most cohort_subjects subjects), each template normalised
  // against the members of other subjects, as `mpuface gallery cohort` does for a gallery.
  ScoreNormSettings norm;
  // The open-set decision's per-probe normalisation (identify/probe_norm.hpp): the calibrated
  // threshold and the decision scores of the open-set rows.
  ProbeNormSettings probe_norm;
  std::size_t cohort_subjects = 300;
  EnrollSettings enroll;
  ProbeSettings probe;
  // Scale (rank-1 against gallery size): the gallery scans of these folders join the gallery as
  // distractor identities ("<folder name>/<subject>"; no probes), and the identification is
  // also scored on the first N gallery columns for each N of gallery_sizes.
  std::vector<std::filesystem::path> distractors;
  std::vector<std::size_t> gallery_sizes;
  float whole_probe_spacing_mm = 4.0f;    // kdtree-classic's whole-face probes
  float whole_gallery_spacing_mm = 2.0f;  // ... and its whole-face targets
  std::size_t max_rank = 10;              // CMC length
  std::size_t histogram_bins = 50;
  // Open-set identification (open_set.hpp): this many subjects, evenly spread over the gallery's
  // subject order (non_mated_subjects()), are left out of the gallery; their probes are the
  // non-mated searches, and the closed-set figures count the other probes only.
  std::size_t non_mated_subjects = 0;
};

// The `count` subjects of `subjects` (distinct, in order) left out by non_mated_subjects:
// every (n / count)-th, evenly spread. Error(kUsage) unless count < the number of subjects.
std::vector<std::string> non_mated_subjects(const std::vector<std::string>& subjects,
                                            std::size_t count);

struct ProbeOutcome {
  std::string label, subject, category, path;
  std::string landmarks = "ok";  // "ok", "fallback" or "failed: <reason>"
  bool acquired = true;          // prepared and matched
  bool has_mate = true;          // its subject is enrolled
  std::size_t frames = 0;  // matched in: 1 + its other frames (ProbeFrames); 0 if not acquired
  bool non_mated = false;  // its subject was left out of the gallery (a non-mated search)
};

// Error rates at a calibration's thresholds, on the probes.
struct CalibratedDecisions {
  double verify_fmr = 0, verify_fnmr = 0;  // impostor pairs >= / genuine pairs < the threshold
  std::size_t genuine = 0, impostor = 0;   // pairs with a score
  double identify_fnir = 0;  // mated searches whose mate is not rank 1 at >= the threshold
  double identify_fpir = 0;  // non-mated searches with a top score >= it (0 without any)
  std::size_t mated = 0, non_mated = 0;
};

struct MatcherEval {
  std::string name;
  std::string error;  // the matcher could not run: no figures
  double ms_per_match = 0, cpu_ms_per_match = 0, wall_s = 0;
  std::size_t pairs = 0;
  ScoreMatrix scores;              // the ranking scores: normalised where `normalised`, else raw
  std::size_t cohort_members = 0;  // 0: raw scores
  bool normalised = false;
  std::vector<ProbeRank> ranks;                      // per probe, probe order
  Identification all;                                // every probe
  std::map<std::string, Identification> categories;  // by manifest category
  Verification verify;
  ScoreHistograms histograms;
  OpenSet open_set;             // where the protocol has non-mated searches (EvalSettings)
  OpenSet open_set_probe_norm;  // the same on the per-probe normalised decision score
  // The decisions a gallery calibrated on this cohort would take (enroll/calibrate.hpp, the
  // default targets), scored on the probes: verify on the raw scores, identify on the ranking's.
  std::optional<GalleryCalibration> calibration;
  CalibratedDecisions calibrated;
  std::vector<double> raw_scores;  // m.scores before normalisation (kept where calibrated)
};

// Rank-1 of one matcher over every probe against the first `gallery_size` gallery columns.
struct ScaleRow {
  std::string matcher;
  std::size_t gallery_size = 0;
  Identification id;
  double ms_per_probe = 0;  // ms_per_match x gallery_size (full matching is linear in N)
};

struct StageTime {
  std::string stage;
  double seconds = 0;
};

struct EvalReport {
  std::string protocol;      // in words: "gallery = frontal1 (61), probes = ... (manifest roles)"
  std::string dataset;       // the folder
  std::string dataset_name;  // model and preset from dataset.json when present
  std::uint64_t seed = 0;    // dataset.json's seed (0 = unknown)
  bool has_seed = false;
  std::string version;  // mpuface version + git describe
  std::string started_utc;
  std::string device;
  int threads = 0;
  std::string weighting;                        // the matchers' height weighting (weighting_name)
  std::string normalisation;                    // "znorm-blend" (identify/score_norm.hpp) or "none"
  std::vector<std::string> gallery_subjects;    // enrolled, column order
  std::vector<std::string> non_mated_subjects;  // left out of the gallery (EvalSettings)
  std::vector<std::string> failed_to_enroll;    // "path: reason"
  std::size_t gallery_scans = 0;                // attempted
  std::vector<ProbeOutcome> probes;             // row order
  std::size_t failed_to_acquire = 0;
  std::vector<std::string> categories;  // probe categories present, kCategoryNames order first
  std::vector<MatcherEval> matchers;
  std::vector<StageTime> stages;
  std::vector<ScaleRow> scale;  // when gallery_sizes was given
  std::size_t distractor_templates = 0;
  double probe_points = 0;  // mean over the acquired probes
};

using EvalProgress = BenchProgress;  // (stage, done, total)

// Error(kUsage) for an unknown matcher or an empty protocol; Error(kIo/kParse) for the dataset.
EvalReport run_eval(const EvalSettings& settings, const EvalProgress& progress = {});

}  // namespace mpuface::eval
