// Inside the side-by-side harness (side_by_side.cpp, side_by_side_items.cpp): the gallery items
// and the probes every matcher row is timed on.
#pragma once

#include <string>
#include <vector>

#include "eval/side_by_side.hpp"

namespace mpuface::detail {

// The items the matchers see: the first N templates, or all of them repeated as distinct copies
// (their own memory, so caches see N different templates) up to N; the raw-scan matchers get
// the same items made of the raw captures (BenchGallery::raw) instead.
struct Items {
  std::vector<Template> template_copies;
  std::vector<Scan> scan_copies, raw_copies;
  std::vector<GalleryItem> items, raw_items;
  std::size_t distinct = 0;
  const std::vector<GalleryItem>& of(const std::string& matcher) const;
};
Items make_items(const BenchGallery& g, std::size_t wanted);

// The gallery's part of the report: items, subjects, cache, template sizes.
void describe_gallery(SideBySideReport& rep, const BenchGallery& gallery, const Items& items);

// Probes of the subjects in the gallery (`used`); the prepared ones are matched (`scans`, and
// their raw captures `raw_scans` for the raw-scan matchers: the same pairs), the failed ones are
// misses.
struct UsedProbes {
  std::vector<const BenchProbe*> used;
  std::vector<const Scan*> scans, raw_scans;
  const std::vector<const Scan*>& of(const std::string& matcher) const;
};
UsedProbes collect_probes(SideBySideReport& rep, const BenchGallery& gallery, const Items& items,
                          const std::vector<BenchProbe>& probes);

}  // namespace mpuface::detail
