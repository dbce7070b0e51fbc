// The side-by-side harness behind `mpuface bench`: every matcher on the same probes,
// the same (probe, gallery item) pairs and the same IcpSettings, in one run, so that the ratio
// to the kd-tree baseline and the rank-1 rates compare like for like.
//
// Data: the gallery is the `gallery_category` scan of each subject of a `mpuface synth` dataset,
// enrolled with build_template and cached as DIR/bench_gallery.db (keyed on the manifest, the
// gallery scans' bytes and the enrollment settings, in DIR/bench_gallery.key); the probes are the
// other categories' scans through prepare_probe (Hu & Liu Sect. 2.3: canonical frame, upper
// face, uniform spacing).
#pragma once

#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "bake/template.hpp"
#include "enroll/enroll_batch.hpp"
#include "eval/basin.hpp"
#include "face/probe.hpp"
#include "match/matcher.hpp"
#include "mpuface/scan.hpp"

namespace mpuface {

// Long stages report here: stage ("enroll", "probes", "match adaptive-cpu", ...), done, total.
using BenchProgress =
    std::function<void(const std::string& stage, std::size_t done, std::size_t total)>;

struct BenchGallery {
  std::vector<std::string> subjects;  // one template a subject, in manifest order
  std::vector<std::string> sources;   // the enrolled scan's file name, item order
  std::vector<Template> templates;
  std::vector<Scan> scans;                   // registered scans (the baselines' targets)
  std::vector<std::filesystem::path> paths;  // the enrolled scan files, item order
  // The gallery captures through the raw-scan matchers' prepare_raw (match/matcher.hpp), item
  // order; run_bench fills them when such a matcher is listed (an empty scan: it failed).
  std::vector<Scan> raw;
  std::vector<std::string> rejected;  // gallery scans enrollment refused, "path: reason"
  bool from_cache = false;
  double enroll_seconds = 0;  // 0 when loaded from the cache
};

// Enrolls the dataset's gallery scans (in parallel) or loads them from the cache. Error(kIo) /
// Error(kParse) for a missing or malformed manifest, Error(kUsage) when no row has the category.
BenchGallery load_bench_gallery(const std::filesystem::path& dataset,
                                const std::string& gallery_category,
                                const EnrollSettings& enroll = {},
                                const BenchProgress& progress = {});

struct BenchProbe {
  std::string subject, category, path;
  Scan scan;  // canonical upper face, resampled (empty when preparation failed)
  std::vector<Scan> alternatives;  // the same in other frames (PreparedProbe::alternatives)
  std::string error;               // why prepare_probe refused it (the probe then counts as a miss)
  std::string landmarks;           // how its frame was found: "hk" or "fallback" (empty on failure)
  double prep_ms = 0;   // prepare_probe's time (when it ran; the cache keeps the first run's)
  bool cached = false;  // read back from DIR/bench_probes/ (same source bytes and settings)
  Scan raw;  // the capture through prepare_raw, for the raw-scan matchers (see BenchGallery::raw)
};

// The probes of `categories` whose subject is in `subjects`, prepared in parallel, manifest order;
// cached in DIR/bench_probes/ keyed on each scan's bytes and the probe settings.
std::vector<BenchProbe> load_bench_probes(const std::filesystem::path& dataset,
                                          const std::vector<std::string>& categories,
                                          const std::vector<std::string>& subjects,
                                          const ProbeSettings& settings = {},
                                          const BenchProgress& progress = {});

// The same two loaders on explicit lists (`mpuface eval`: manifest roles, GavabDB folders).
// The gallery is cached as cache_dir/<cache_name>.db (+ .key: the jobs' bytes, the settings and
// `key_extra`); with one_per_subject false every job's template is kept. Probes are cached in
// cache_dir/<probe_cache_dir(settings)>/, keyed per scan.
struct ProbeJob {
  std::string subject, category;
  std::filesystem::path path;
};
BenchGallery load_gallery_jobs(const std::vector<EnrollJob>& jobs,
                               const std::filesystem::path& cache_dir,
                               const std::string& cache_name, const std::string& key_extra,
                               const EnrollSettings& enroll, const BenchProgress& progress,
                               bool one_per_subject);
std::vector<BenchProbe> load_probe_jobs(const std::vector<ProbeJob>& jobs,
                                        const std::filesystem::path& cache_dir,
                                        const ProbeSettings& settings,
                                        const BenchProgress& progress,
                                        const std::string& stage = "probes");
// The captures as a raw-scan matcher takes them: each job's file read and put through the
// matcher table's prepare_raw of `matcher`, in parallel, job order (the result in `scan`, its
// time in prep_ms, landmarks "not used"); a file that cannot be read or prepared keeps the
// reason in `error`. Not cached: it is a small fraction of a probe's landmark preparation.
std::vector<BenchProbe> load_raw_jobs(const std::vector<ProbeJob>& jobs, const std::string& matcher,
                                      const BenchProgress& progress,
                                      const std::string& stage = "raw captures");
// run_bench's part of it: BenchGallery::raw from the gallery's paths and BenchProbe::raw for
// every probe, through `matcher`'s prepare_raw (a capture that failed is left empty, and the
// matcher's row then fails naming the item).
void attach_raw_captures(const std::string& matcher, BenchGallery& gallery,
                         std::vector<BenchProbe>& probes, const BenchProgress& progress = {});
// "opencl: DEVICE (PLATFORM)" for the OpenCL device `device_spec` selects (cl::select_device),
// or "opencl: unavailable (why)": how the reports name where "adaptive" ran.
std::string opencl_device_label(const std::string& device_spec);

// "bench_probes" for upper-face probes, "bench_probes_whole" for whole faces (kdtree-classic),
// with the spacing appended when it is not the default 2 mm.
std::string probe_cache_dir(const ProbeSettings& settings);

enum class NormalChoice { kGradient, kProbe, kBoth };  // --normal gradient|probe|both

using MatcherFactory =
    std::function<std::unique_ptr<Matcher>(const std::string&, const MatcherOptions&)>;

struct SideBySideSettings {
  std::vector<std::string> matchers;  // make_matcher names; "NAME[probe]" / "NAME[gradient]" pin
                                      // the correspondence normal of one entry
  std::size_t gallery_size = 0;       // items; 0 = one a subject; more than the subjects:
                                      // the templates repeated as distinct copies (throughput)
  NormalChoice normal = NormalChoice::kGradient;  // for the adaptive (SDF) matchers
  int threads = 2;                                // OpenMP threads of the CPU matchers
  std::string device;                             // OpenCL device spec ("adaptive")
  IcpSettings icp;                                // the same for every matcher
  std::size_t kdtree_reference_pairs = 200;       // kdtree not listed: timed on this many pairs
  bool basin = false;                             // run the convergence basin study too
  BasinSettings basin_settings;
  MatcherFactory factory;  // empty = make_matcher (tests inject failing matchers)
};

struct RankCount {
  std::size_t hits = 0, total = 0;
  double rate() const { return total ? static_cast<double>(hits) / total : 0.0; }
};

struct MatcherRow {
  std::string name;     // the row label: "adaptive-cpu", "adaptive-cpu[probe]"
  std::string matcher;  // the make_matcher name
  CorrespondenceNormal normal = CorrespondenceNormal::kSdfGradient;
  std::string error;  // set when the matcher could not be made, prepared or run
  std::size_t pairs = 0;
  double prepare_ms = 0, wall_ms = 0;       // prepare() plus one warm-up pair; the timed batch
  double cpu_ms = 0, cpu_ms_per_match = 0;  // process CPU time of the batch (all threads)
  double gallery_kb = 0;  // Matcher::gallery_bytes() a gallery item after prepare (KiB)
  double ms_per_match = 0, matches_per_s = 0, ratio_vs_kdtree = 0;  // wall clock
  double cpu_ratio_vs_kdtree = 0;  // the same by CPU time (steadier on a shared machine)
  double mean_iterations = 0, converged_fraction = 0, mean_inlier_fraction = 0;
  RankCount rank1;  // over every probe (failed ones are misses)
  std::map<std::string, RankCount> per_category;
  bool has_basin = false;
  BasinTable basin;
  std::string basin_error;
};

struct SideBySideReport {
  int threads = 0;
  std::string device;       // the OpenCL device when "adaptive" runs, else the CPU
  double probe_points = 0;  // mean over the prepared probes
  std::size_t probe_points_min = 0, probe_points_max = 0;
  int iterations = 0;  // IcpSettings::max_iterations (the same for every matcher)
  std::size_t gallery_items = 0, distinct_subjects = 0;
  bool repeated_gallery = false;  // rank-1 then over the distinct subjects only
  std::size_t probes = 0, probe_failures = 0;
  std::vector<std::string> categories;
  std::vector<MatcherRow> rows;
  bool kdtree_listed = false;  // false: the kd-tree reference ran on a subset of the pairs
  std::size_t kdtree_reference_pairs = 0;
  double kdtree_ms_per_match = 0, kdtree_cpu_ms_per_match = 0;
  double peak_rss_mb = 0;
  bool gallery_from_cache = false;
  double enroll_seconds = 0;
  std::size_t gallery_rejected = 0;  // gallery scans enrollment refused (their probes left out)
  double template_kb = 0;            // mean stored size of the distinct templates (KiB)
  double device_kb = 0;              // adaptive's device buffers a gallery item (KiB; 0: not run)
  double probe_prep_ms = 0;          // mean prepare_probe time
  BasinSettings basin;               // what the basin study (when run) used
};

// The row labels the list expands to (normal variants included); Error(kUsage) for an empty
// list, an unknown matcher name or an unknown [suffix]. Checked before any work.
std::vector<MatcherRow> expand_matchers(const std::vector<std::string>& names, NormalChoice normal);

// Times every matcher on (every probe x every gallery item). A matcher that throws becomes an
// error row and the run goes on.
SideBySideReport run_side_by_side(const BenchGallery& gallery,
                                  const std::vector<BenchProbe>& probes,
                                  const SideBySideSettings& settings,
                                  const BenchProgress& progress = {});

// The whole harness on a dataset: gallery (cached), probes, run_side_by_side.
struct BenchRun {
  std::filesystem::path dataset;
  std::string gallery_category = "frontal1";
  std::vector<std::string> probe_categories = {"frontal2", "arriba", "abajo",
                                               "sonrisa",  "risa",   "gesto"};
  EnrollSettings enroll;
  ProbeSettings probe;
  SideBySideSettings side;
};
SideBySideReport run_bench(const BenchRun& run, const BenchProgress& progress = {});

// {"threads", "device", "probe_points", "iterations", "matchers": {NAME: {"ms_per_match",
// "matches_per_s", "ratio_vs_kdtree", "rank1", ...}}, ...}, as text.
std::string bench_json(const SideBySideReport& report);
// The side-by-side table (and the basin table when run), for the terminal and docs/benchmarks.md.
std::string bench_table(const SideBySideReport& report);

}  // namespace mpuface
