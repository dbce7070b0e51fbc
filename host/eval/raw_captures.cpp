// The raw captures for the raw-scan matchers (side_by_side.hpp): the files as read, through the
// matcher table's prepare_raw (for "kdtree-centroid": the cut around the point nearest the
// camera, the voxel grid, normals), without landmarks.
#include <chrono>
#include <string>

#include "core/clock.hpp"
#include "eval/side_by_side.hpp"
#include "mpuface/error.hpp"
#include "mpuface/scan_io.hpp"

namespace mpuface {

std::vector<BenchProbe> load_raw_jobs(const std::vector<ProbeJob>& jobs, const std::string& matcher,
                                      const BenchProgress& progress, const std::string& stage) {
  const MatcherInfo& info = matcher_info(matcher);
  if (!info.prepare_raw) {
    throw Error(ErrorKind::kUsage, "matcher '" + matcher + "' does not take raw captures");
  }
  std::vector<BenchProbe> out(jobs.size());
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    out[i].subject = jobs[i].subject;
    out[i].category = jobs[i].category;
    out[i].path = jobs[i].path.string();
  }
  std::size_t done = 0;
  if (progress) progress(stage, 0, out.size());
  const auto n = static_cast<std::ptrdiff_t>(out.size());
#pragma omp parallel for schedule(dynamic, 1)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    BenchProbe& p = out[static_cast<std::size_t>(i)];
    try {
      if (p.path.empty()) throw Error(ErrorKind::kIo, "no scan file is known for this item");
      const Scan raw = read_scan(p.path);
      const auto t0 = std::chrono::steady_clock::now();
      p.scan = info.prepare_raw(raw, p.path);
      p.prep_ms = ms_since(t0);
      p.landmarks = "not used";
    } catch (const Error& e) {
      p.error = e.what();
    }
#pragma omp critical(mpuface_raw_capture_progress)
    if (progress) progress(stage, ++done, out.size());
  }
  return out;
}

void attach_raw_captures(const std::string& matcher, BenchGallery& gallery,
                         std::vector<BenchProbe>& probes, const BenchProgress& progress) {
  std::vector<ProbeJob> jobs;
  for (std::size_t i = 0; i < gallery.subjects.size(); ++i) {
    jobs.push_back({gallery.subjects[i], "", i < gallery.paths.size() ? gallery.paths[i] : ""});
  }
  std::vector<BenchProbe> g = load_raw_jobs(jobs, matcher, progress, "raw captures (gallery)");
  gallery.raw.clear();
  for (BenchProbe& p : g) gallery.raw.push_back(std::move(p.scan));
  jobs.clear();
  for (const BenchProbe& p : probes) jobs.push_back({p.subject, p.category, p.path});
  std::vector<BenchProbe> r = load_raw_jobs(jobs, matcher, progress, "raw captures (probes)");
  for (std::size_t i = 0; i < probes.size(); ++i) probes[i].raw = std::move(r[i].scan);
}

}  // namespace mpuface
