// The side-by-side harness (side_by_side.hpp): every matcher times the same match_batch of
// (all probes x all gallery items) from the identity (probes and templates are both in the
// canonical frame; a raw-scan matcher gets the same pairs made of the raw captures), then rank-1
// is read off the scores.
#include "eval/side_by_side.hpp"
#include "eval/side_by_side_detail.hpp"

#include <omp.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <fstream>
#include <limits>
#include <set>

#include "cl/devices.hpp"
#include "core/clock.hpp"
#include "geometry/preprocess.hpp"
#include "match/matchers.hpp"
#include "mpuface/error.hpp"

namespace mpuface {
namespace {

using Clock = std::chrono::steady_clock;
using detail::Items;
using detail::UsedProbes;

// A NaN or infinite score (a broken matcher) ranks last instead of breaking the comparison.
double rank_key(double score) {
  return std::isfinite(score) ? score : -std::numeric_limits<double>::infinity();
}

std::string cpu_name() {
  std::ifstream in("/proc/cpuinfo");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("model name", 0) == 0) {
      const std::size_t colon = line.find(':');
      if (colon != std::string::npos) return line.substr(line.find_first_not_of(' ', colon + 1));
    }
  }
  return "unknown CPU";
}

double peak_rss_mb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;  // ru_maxrss is in KiB on Linux
}

// Runs one matcher on the pairs; fills the timing fields. Throws what the matcher throws.
std::vector<MatchResult> time_matcher(const MatcherFactory& factory, MatcherRow& row,
                                      const SideBySideSettings& s, const Items& items,
                                      const std::vector<const Scan*>& probes,
                                      const std::vector<MatchPair>& pairs,
                                      std::unique_ptr<Matcher>& keep) {
  const MatcherOptions options{s.device, s.threads};
  auto t0 = Clock::now();
  keep = factory(row.matcher, options);
  const std::vector<GalleryItem>& gallery = items.of(row.matcher);
  if (gallery.size() != items.items.size()) {
    throw Error(ErrorKind::kUsage, row.matcher +
                                       ": the gallery's raw captures are not loaded "
                                       "(attach_raw_captures, side_by_side.hpp)");
  }
  keep->prepare(gallery);
  row.gallery_kb = static_cast<double>(keep->gallery_bytes()) / 1024.0 /
                   static_cast<double>(std::max<std::size_t>(1, gallery.size()));
  IcpSettings icp = s.icp;
  icp.normal = row.normal;
  // One warm-up pair outside the timing: lazy set-up (an OpenCL program build, first-touch page
  // faults) is not a per-match cost.
  if (!pairs.empty()) keep->match_batch(probes, {pairs.front()}, icp);
  row.prepare_ms = ms_since(t0);
  const double cpu0 = process_cpu_ms();
  t0 = Clock::now();
  std::vector<MatchResult> results = keep->match_batch(probes, pairs, icp);
  row.wall_ms = ms_since(t0);
  row.cpu_ms = process_cpu_ms() - cpu0;
  row.pairs = pairs.size();
  if (!pairs.empty()) {
    row.ms_per_match = row.wall_ms / static_cast<double>(pairs.size());
    row.cpu_ms_per_match = row.cpu_ms / static_cast<double>(pairs.size());
    row.matches_per_s = row.wall_ms > 0 ? 1000.0 * pairs.size() / row.wall_ms : 0.0;
  }
  return results;
}

// Rank-1 over the distinct subjects (the best-scoring distinct item; ties: the lower index) and
// the row's means. `results` are probe-major over the prepared probes of `used`.
void score_row(MatcherRow& row, const std::vector<const BenchProbe*>& used,
               const std::vector<MatchResult>& results, const Items& items,
               const std::vector<std::string>& subjects) {
  std::size_t prepared = 0;
  for (const BenchProbe* p : used) {
    RankCount& cat = row.per_category[p->category];
    ++row.rank1.total;
    ++cat.total;
    if (!p->error.empty()) continue;
    const std::size_t base = prepared++ * items.items.size();
    std::size_t best = 0;
    for (std::size_t i = 1; i < items.distinct; ++i) {
      if (rank_key(results[base + i].score) > rank_key(results[base + best].score)) best = i;
    }
    if (subjects[best] == p->subject) {
      ++row.rank1.hits;
      ++cat.hits;
    }
  }
  for (const MatchResult& r : results) {
    row.mean_iterations += r.iterations;
    row.converged_fraction += r.converged ? 1 : 0;
    row.mean_inlier_fraction += r.inlier_fraction;
  }
  if (!results.empty()) {
    const double n = static_cast<double>(results.size());
    row.mean_iterations /= n;
    row.converged_fraction /= n;
    row.mean_inlier_fraction /= n;
  }
}

// Every matcher row on every pair (and the basin study when asked); a row's error is kept.
void run_rows(SideBySideReport& rep, const SideBySideSettings& s, const MatcherFactory& factory,
              const BenchGallery& gallery, const Items& items, const UsedProbes& probes,
              const std::vector<MatchPair>& pairs, const BenchProgress& progress) {
  std::vector<BasinCase> basin_cases;
  if (s.basin) {
    for (std::size_t i = 0; i < items.distinct; ++i) {
      const float spacing = static_cast<float>(s.basin_settings.probe_spacing_mm);
      basin_cases.push_back(
          {i, spacing > 0 ? resample_uniform(gallery.scans[i], spacing) : gallery.scans[i]});
    }
  }
  for (MatcherRow& row : rep.rows) {
    if (progress) progress("match " + row.name, 0, 1);
    std::unique_ptr<Matcher> m;
    std::vector<MatchResult> results;
    try {
      results = time_matcher(factory, row, s, items, probes.of(row.matcher), pairs, m);
    } catch (const std::exception& e) {
      row.error = e.what();
      if (progress) progress("match " + row.name, 1, 1);
      continue;
    }
    if (progress) progress("match " + row.name, 1, 1);
    score_row(row, probes.used, results, items, gallery.subjects);
    if (!s.basin) continue;
    if (matcher_raw_scans(row.matcher)) {
      // The basin perturbs canonical gallery scans around the identity: not this one's input.
      row.basin_error = "not run: the basin study's probes are canonical scans, not raw captures";
      continue;
    }
    if (progress) progress("basin " + row.name, 0, 1);
    IcpSettings icp = s.icp;
    icp.normal = row.normal;
    try {
      row.basin = run_basin(*m, basin_cases, s.basin_settings, icp);
      row.has_basin = true;
    } catch (const std::exception& e) {
      row.basin_error = e.what();
    }
    if (progress) progress("basin " + row.name, 1, 1);
  }
}

// The kd-tree reference: the listed "kdtree" row (returned), else kdtree timed on a strided
// subset of the pairs (nullptr returned).
const MatcherRow* kdtree_reference(SideBySideReport& rep, const SideBySideSettings& s,
                                   const Items& items, const UsedProbes& probes,
                                   const std::vector<MatchPair>& pairs,
                                   const BenchProgress& progress) {
  auto listed = std::find_if(rep.rows.begin(), rep.rows.end(), [](const MatcherRow& r) {
    return r.matcher == "kdtree" && r.normal == CorrespondenceNormal::kSdfGradient;
  });
  rep.kdtree_listed = listed != rep.rows.end();
  if (rep.kdtree_listed) {
    rep.kdtree_reference_pairs = listed->pairs;
    rep.kdtree_ms_per_match = listed->error.empty() ? listed->ms_per_match : 0.0;
    rep.kdtree_cpu_ms_per_match = listed->error.empty() ? listed->cpu_ms_per_match : 0.0;
    return &*listed;
  }
  if (pairs.empty() || s.kdtree_reference_pairs == 0) return nullptr;
  const std::size_t stride = std::max<std::size_t>(1, pairs.size() / s.kdtree_reference_pairs);
  std::vector<MatchPair> subset;
  for (std::size_t k = 0; k < pairs.size() && subset.size() < s.kdtree_reference_pairs;
       k += stride) {
    subset.push_back(pairs[k]);
  }
  if (progress) progress("match kdtree (reference subset)", 0, 1);
  MatcherRow ref;
  ref.matcher = "kdtree";
  std::unique_ptr<Matcher> m;
  try {
    time_matcher(make_matcher, ref, s, items, probes.scans, subset, m);
    rep.kdtree_reference_pairs = subset.size();
    rep.kdtree_ms_per_match = ref.ms_per_match;
    rep.kdtree_cpu_ms_per_match = ref.cpu_ms_per_match;
  } catch (const std::exception&) {
    rep.kdtree_ms_per_match = rep.kdtree_cpu_ms_per_match = 0;  // no reference: ratios stay 0
  }
  if (progress) progress("match kdtree (reference subset)", 1, 1);
  return nullptr;
}

void fill_ratios(SideBySideReport& rep, const MatcherRow* kdtree_row) {
  for (MatcherRow& row : rep.rows) {
    if (row.error.empty() && row.ms_per_match > 0 && rep.kdtree_ms_per_match > 0) {
      row.ratio_vs_kdtree = &row == kdtree_row ? 1.0 : rep.kdtree_ms_per_match / row.ms_per_match;
      if (row.cpu_ms_per_match > 0) {
        row.cpu_ratio_vs_kdtree =
            &row == kdtree_row ? 1.0 : rep.kdtree_cpu_ms_per_match / row.cpu_ms_per_match;
      }
    }
  }
}

// The CPU, or the OpenCL device when an "adaptive" row ran.
std::string report_device(const SideBySideReport& rep, const SideBySideSettings& s) {
  for (const MatcherRow& row : rep.rows) {
    if (row.matcher == "adaptive") return opencl_device_label(s.device);
  }
  return "cpu: " + cpu_name();
}

}  // namespace

std::string opencl_device_label(const std::string& device_spec) {
  try {
    const cl::DeviceInfo d = cl::select_device(device_spec);
    return "opencl: " + d.name + " (" + d.platform + ")";
  } catch (const std::exception& e) {
    return std::string("opencl: unavailable (") + e.what() + ")";
  }
}

SideBySideReport run_side_by_side(const BenchGallery& gallery,
                                  const std::vector<BenchProbe>& probes,
                                  const SideBySideSettings& s, const BenchProgress& progress) {
  SideBySideReport rep;
  rep.rows = expand_matchers(s.matchers, s.normal);
  if (gallery.templates.empty()) {
    throw Error(ErrorKind::kUsage, "bench: the gallery is empty (every gallery scan refused?)");
  }
  if (s.threads > 0) omp_set_num_threads(s.threads);
  rep.threads = s.threads > 0 ? s.threads : omp_get_max_threads();
  rep.iterations = s.icp.max_iterations;
  const MatcherFactory factory = s.factory ? s.factory : MatcherFactory(make_matcher);
  const Items items = detail::make_items(gallery, s.gallery_size);
  detail::describe_gallery(rep, gallery, items);
  rep.basin = s.basin_settings;
  const UsedProbes used = detail::collect_probes(rep, gallery, items, probes);
  std::vector<MatchPair> pairs;
  for (std::size_t p = 0; p < used.scans.size(); ++p) {
    for (std::size_t i = 0; i < items.items.size(); ++i) pairs.push_back({p, i, {}});
  }
  for (MatchPair& pair : pairs) pair.initial = Eigen::Isometry3d::Identity();
  run_rows(rep, s, factory, gallery, items, used, pairs, progress);
  fill_ratios(rep, kdtree_reference(rep, s, items, used, pairs, progress));
  rep.device = report_device(rep, s);
  for (const MatcherRow& row : rep.rows) {
    if (row.matcher == "adaptive") rep.device_kb = row.gallery_kb;
  }
  rep.peak_rss_mb = peak_rss_mb();
  return rep;
}

}  // namespace mpuface
