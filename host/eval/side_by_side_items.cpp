// The harness's gallery items and probes (side_by_side_detail.hpp).
#include <algorithm>
#include <set>

#include "eval/side_by_side_detail.hpp"

namespace mpuface::detail {

const std::vector<GalleryItem>& Items::of(const std::string& matcher) const {
  return matcher_raw_scans(matcher) ? raw_items : items;
}

const std::vector<const Scan*>& UsedProbes::of(const std::string& matcher) const {
  return matcher_raw_scans(matcher) ? raw_scans : scans;
}

Items make_items(const BenchGallery& g, std::size_t wanted) {
  Items out;
  const std::size_t n = g.templates.size();
  const std::size_t total = wanted == 0 ? n : wanted;
  const bool raw = g.raw.size() == n;
  out.distinct = std::min(n, total);
  if (total > n) {
    out.template_copies.reserve(total - n);
    out.scan_copies.reserve(total - n);
    out.raw_copies.reserve(raw ? total - n : 0);
    for (std::size_t i = n; i < total; ++i) {
      out.template_copies.push_back(g.templates[i % n]);
      out.scan_copies.push_back(g.scans[i % n]);
      if (raw) out.raw_copies.push_back(g.raw[i % n]);
    }
  }
  for (std::size_t i = 0; i < total; ++i) {
    if (i < n) {
      out.items.push_back({&g.templates[i], &g.scans[i]});
      if (raw) out.raw_items.push_back({&g.templates[i], &g.raw[i]});
    } else {
      out.items.push_back({&out.template_copies[i - n], &out.scan_copies[i - n]});
      if (raw) out.raw_items.push_back({&out.template_copies[i - n], &out.raw_copies[i - n]});
    }
  }
  return out;
}

void describe_gallery(SideBySideReport& rep, const BenchGallery& gallery, const Items& items) {
  rep.gallery_items = items.items.size();
  rep.distinct_subjects = items.distinct;
  rep.repeated_gallery = items.items.size() > items.distinct;
  rep.gallery_from_cache = gallery.from_cache;
  rep.enroll_seconds = gallery.enroll_seconds;
  rep.gallery_rejected = gallery.rejected.size();
  for (const Template& t : gallery.templates) {
    rep.template_kb += static_cast<double>(serialize_template(t).size()) / 1024.0;
  }
  rep.template_kb /= static_cast<double>(gallery.templates.size());
}

UsedProbes collect_probes(SideBySideReport& rep, const BenchGallery& gallery, const Items& items,
                          const std::vector<BenchProbe>& probes) {
  const std::set<std::string> in_gallery(gallery.subjects.begin(),
                                         gallery.subjects.begin() + items.distinct);
  UsedProbes out;
  double prep_ms = 0;
  for (const BenchProbe& p : probes) {
    if (!in_gallery.count(p.subject)) continue;
    out.used.push_back(&p);
    if (std::find(rep.categories.begin(), rep.categories.end(), p.category) ==
        rep.categories.end()) {
      rep.categories.push_back(p.category);
    }
    if (!p.error.empty()) {
      ++rep.probe_failures;
      continue;
    }
    const std::size_t n = p.scan.points.size();
    rep.probe_points += static_cast<double>(n);
    rep.probe_points_min = out.scans.empty() ? n : std::min(rep.probe_points_min, n);
    rep.probe_points_max = std::max(rep.probe_points_max, n);
    prep_ms += p.prep_ms;
    out.scans.push_back(&p.scan);
    out.raw_scans.push_back(&p.raw);
  }
  rep.probes = out.used.size();
  if (!out.scans.empty()) {
    rep.probe_points /= static_cast<double>(out.scans.size());
    rep.probe_prep_ms = prep_ms / static_cast<double>(out.scans.size());
  }
  return out;
}

}  // namespace mpuface::detail
