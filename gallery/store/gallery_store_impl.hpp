// GalleryStore's state, shared by the files that implement it (gallery_store.cpp,
// gallery_cohort.cpp).
#pragma once

#include <filesystem>
#include <optional>

#include "store/gallery_store.hpp"
#include "store/sqlite_db.hpp"

namespace mpuface {

struct GalleryStore::Impl {
  std::filesystem::path path;
  sqlite::Database db;
  std::optional<GalleryMigration> migration;  // what open() did to an older schema
};

}  // namespace mpuface
