// A stored gallery loaded for matching: every template of a GalleryStore as a LoadedGallery.
#pragma once

#include "identify/identify.hpp"
#include "store/gallery_store.hpp"

namespace mpuface {

// Loads every template (and, with `with_scans`, the registered scans the baselines need:
// matcher_needs_scans), in the store's template id order.
LoadedGallery load_gallery(const GalleryStore& store, bool with_scans);
// The same without the templates (`templates` empty): for a matcher that takes them straight
// from the store (Matcher::prepare_streamed, store.load_template).
LoadedGallery load_gallery_index(const GalleryStore& store);

}  // namespace mpuface
