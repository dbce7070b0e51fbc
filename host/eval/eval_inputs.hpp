// The inputs run_eval (eval.cpp) gives each kind of matcher of the matcher table
// (match/matcher.hpp): the canonical upper-face crops, the whole canonical faces
// (kdtree-classic) or the raw captures (kdtree-centroid, the naive peer), each with its gallery
// items.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "eval/eval.hpp"
#include "eval/protocol.hpp"

namespace mpuface::eval {

struct ProbeSets {
  std::vector<BenchProbe> cropped, whole, raw;  // protocol probe order, each
  std::vector<BenchProbe> gallery_whole;        // protocol gallery order
  std::vector<BenchProbe> gallery_raw;          // gallery item order (BenchGallery::paths)
  bool need_crop = false, need_whole = false;
  // The set the report's probe outcomes come from: the crops when a matcher takes them, else
  // the whole faces, else the raw captures.
  const std::vector<BenchProbe>& main() const;
  const std::vector<BenchProbe>& of(const std::string& matcher) const;
};

// The sets the listed matchers need (the crops and whole faces cached, the raw captures not);
// the stages' times go into r.stages.
ProbeSets prepare_probes(EvalReport& r, const EvalSettings& s, const Protocol& protocol,
                         const BenchGallery& gallery, const std::filesystem::path& cache,
                         const EvalProgress& progress);

// Gallery items: the templates with their registered (cropped) scans, with the whole faces, or
// with the raw captures. raw_error: the first gallery capture a raw-scan matcher cannot take.
struct GalleryItems {
  std::vector<GalleryItem> cropped, whole, raw;
  std::string raw_error;
  const std::vector<GalleryItem>& of(const std::string& matcher) const;
};
GalleryItems gallery_items(const BenchGallery& gallery, const ProbeSets& probes);

}  // namespace mpuface::eval
