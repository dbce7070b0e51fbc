#include "store/gallery_load.hpp"

#include <map>
#include <utility>

namespace mpuface {

namespace {

// Score normalisation: every template's statistics, or none (a template without them, enrolled
// before the cohort was built, keeps its raw score: CohortStats::members 0).
void add_norms(const GalleryStore& store, LoadedGallery& g) {
  const CohortInfo cohort = store.cohort_info();
  if (cohort.scale.valid() && !cohort.matcher.empty()) {
    std::map<std::int64_t, CohortStats> by_id;
    for (const auto& [id, stats] : store.template_norms()) by_id[id] = stats;
    g.norms.reserve(g.template_ids.size());
    for (const std::int64_t id : g.template_ids) {
      const auto it = by_id.find(id);
      g.norms.push_back(it == by_id.end() ? CohortStats{} : it->second);
    }
    g.norm_scale = cohort.scale;
    g.norm_matcher = cohort.matcher;
  }
}

}  // namespace

LoadedGallery load_gallery(const GalleryStore& store, bool with_scans) {
  LoadedGallery g;
  g.name = store.path().string();
  std::vector<GalleryStore::Loaded> loaded = store.load_templates();
  g.templates.reserve(loaded.size());
  for (GalleryStore::Loaded& l : loaded) {
    g.subjects.push_back(l.row.subject);
    g.template_ids.push_back(l.row.id);
    g.sources.push_back(l.row.source_name);
    g.templates.push_back(std::move(l.tmpl));
    if (l.format_version < kTemplateFormatVersion) ++g.older_templates;
  }
  add_norms(store, g);
  if (with_scans) {
    g.scans.reserve(g.template_ids.size());
    for (const std::int64_t id : g.template_ids) g.scans.push_back(store.load_scan(id));
  }
  return g;
}

LoadedGallery load_gallery_index(const GalleryStore& store) {
  LoadedGallery g;
  g.name = store.path().string();
  for (const TemplateRow& row : store.templates()) {
    g.subjects.push_back(row.subject);
    g.template_ids.push_back(row.id);
    g.sources.push_back(row.source_name);
  }
  g.older_templates = store.older_templates();
  add_norms(store, g);
  return g;
}

}  // namespace mpuface
