// Templates of an older format (bake/template.hpp): counted without decoding them (the version
// is the 4 bytes after the magic), and rewritten in the current format. Reading an older
// template converts it exactly, so a gallery works before it is upgraded; upgrading saves the
// conversion on every open and the bytes of the older layout.
#include <string>
#include <vector>

#include "bake/template.hpp"
#include "mpuface/error.hpp"
#include "store/gallery_store.hpp"
#include "store/gallery_store_impl.hpp"

namespace mpuface {
namespace {

// The current version as the blob stores it (little-endian u32), for SQL to compare with.
std::string current_version_bytes() {
  std::string v(4, '\0');
  for (int i = 0; i < 4; ++i)
    v[static_cast<std::size_t>(i)] = static_cast<char>(kTemplateFormatVersion >> (8 * i));
  return v;
}

}  // namespace

std::size_t GalleryStore::older_templates() const {
  auto st = impl_->db.prepare("SELECT count(*) FROM templates WHERE substr(blob, 5, 4) != ?1");
  st.bind_blob(1, current_version_bytes());
  return st.step() ? static_cast<std::size_t>(st.integer(0)) : 0;
}

std::size_t GalleryStore::upgrade_templates() {
  const sqlite::Database& db = impl_->db;
  sqlite::Transaction tx(db);
  // The ids first: rows are not rewritten under a statement that is stepping over them.
  std::vector<std::int64_t> ids;
  auto older = db.prepare("SELECT id FROM templates WHERE substr(blob, 5, 4) != ?1 ORDER BY id");
  older.bind_blob(1, current_version_bytes());
  while (older.step()) ids.push_back(older.integer(0));
  auto read = db.prepare("SELECT blob, checksum FROM templates WHERE id = ?1");
  auto update = db.prepare("UPDATE templates SET blob = ?2, checksum = ?3 WHERE id = ?1");
  for (const std::int64_t id : ids) {
    read.bind(1, id);
    if (!read.step()) throw Error(ErrorKind::kInternal, "upgrade: template row vanished");
    const std::string_view blob = read.blob(0);
    const std::string name = impl_->path.string() + ": template " + std::to_string(id);
    if (crc32(blob) != static_cast<std::uint32_t>(read.integer(1))) {
      throw_parse(name, "checksum mismatch (nothing was upgraded)");
    }
    const std::string now = serialize_template(deserialize_template(blob, name));
    read.reset();
    update.bind(1, id).bind_blob(2, now).bind(3, std::int64_t{crc32(now)});
    update.run();
    update.reset();
  }
  tx.commit();
  return ids.size();
}

}  // namespace mpuface
