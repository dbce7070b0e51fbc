#include "store/gallery_load.hpp"

#include <utility>

namespace mpuface {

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
  }
  if (with_scans) {
    g.scans.reserve(g.template_ids.size());
    for (const std::int64_t id : g.template_ids) g.scans.push_back(store.load_scan(id));
  }
  return g;
}

}  // namespace mpuface
