// The probe sets and gallery items of run_eval's matchers (eval_inputs.hpp).
#include "eval/eval_inputs.hpp"

#include <algorithm>
#include <chrono>
#include <map>

#include "core/clock.hpp"

namespace mpuface::eval {

const std::vector<BenchProbe>& ProbeSets::main() const {
  return need_crop ? cropped : need_whole ? whole : raw;
}

const std::vector<BenchProbe>& ProbeSets::of(const std::string& matcher) const {
  return matcher_raw_scans(matcher) ? raw : matcher_whole_face(matcher) ? whole : cropped;
}

const std::vector<GalleryItem>& GalleryItems::of(const std::string& matcher) const {
  return matcher_raw_scans(matcher) ? raw : matcher_whole_face(matcher) ? whole : cropped;
}

ProbeSets prepare_probes(EvalReport& r, const EvalSettings& s, const Protocol& protocol,
                         const BenchGallery& gallery, const std::filesystem::path& cache,
                         const EvalProgress& progress) {
  ProbeSets out;
  const auto raw_matcher = std::find_if(s.matchers.begin(), s.matchers.end(),
                                        [](const std::string& n) { return matcher_raw_scans(n); });
  for (const std::string& n : s.matchers) {
    if (matcher_raw_scans(n)) continue;
    (matcher_whole_face(n) ? out.need_whole : out.need_crop) = true;
  }
  auto t0 = std::chrono::steady_clock::now();
  if (out.need_crop) {
    out.cropped = load_probe_jobs(protocol.probes, cache, s.probe, progress, "probes");
  }
  if (out.need_whole) {
    ProbeSettings ws = s.probe;
    ws.upper_face_only = false;
    ws.spacing_mm = s.whole_probe_spacing_mm;
    out.whole = load_probe_jobs(protocol.probes, cache, ws, progress, "probes (whole face)");
    std::vector<ProbeJob> jobs;
    for (const EnrollJob& j : protocol.gallery) jobs.push_back({j.subject, "", j.path});
    ws.spacing_mm = s.whole_gallery_spacing_mm;
    out.gallery_whole = load_probe_jobs(jobs, cache, ws, progress, "gallery (whole face)");
  }
  r.stages.push_back({"probes", seconds_since(t0)});
  if (raw_matcher == s.matchers.end()) return out;
  // The raw captures (the naive peer's input): every probe, and each gallery item's file.
  t0 = std::chrono::steady_clock::now();
  out.raw = load_raw_jobs(protocol.probes, *raw_matcher, progress, "raw captures (probes)");
  std::vector<ProbeJob> jobs;
  for (std::size_t i = 0; i < gallery.subjects.size(); ++i) {
    jobs.push_back({gallery.subjects[i], "", i < gallery.paths.size() ? gallery.paths[i] : ""});
  }
  out.gallery_raw = load_raw_jobs(jobs, *raw_matcher, progress, "raw captures (gallery)");
  r.stages.push_back({"raw captures", seconds_since(t0)});
  return out;
}

GalleryItems gallery_items(const BenchGallery& gallery, const ProbeSets& probes) {
  std::map<std::string, const Scan*> whole_by_path;
  for (const BenchProbe& g : probes.gallery_whole) {
    if (g.error.empty()) whole_by_path[std::filesystem::path(g.path).filename().string()] = &g.scan;
  }
  static const Scan kEmpty;
  GalleryItems out;
  for (std::size_t i = 0; i < gallery.templates.size(); ++i) {
    out.cropped.push_back({&gallery.templates[i], &gallery.scans[i]});
    const std::string file = std::filesystem::path(gallery.sources[i]).filename().string();
    const auto it = whole_by_path.find(file);
    out.whole.push_back({&gallery.templates[i], it == whole_by_path.end() ? &kEmpty : it->second});
    if (i < probes.gallery_raw.size()) {
      const BenchProbe& g = probes.gallery_raw[i];
      out.raw.push_back({&gallery.templates[i], &g.scan});
      if (!g.error.empty() && out.raw_error.empty()) {
        out.raw_error = "gallery capture " + gallery.sources[i] + ": " + g.error;
      }
    }
  }
  return out;
}

}  // namespace mpuface::eval
