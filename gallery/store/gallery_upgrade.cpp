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

// The ids of the templates whose blob is a template of a version below the current one (its
// first 8 bytes decide: a newer or unknown blob is not "older", it is left to the checks).
std::vector<std::int64_t> older_ids(const sqlite::Database& db) {
  std::vector<std::int64_t> ids;
  auto st = db.prepare("SELECT id, substr(blob, 1, 8) FROM templates ORDER BY id");
  while (st.step()) {
    const std::uint32_t v = template_format_version(st.blob(1));
    if (v >= kOldestTemplateFormatVersion && v < kTemplateFormatVersion) {
      ids.push_back(st.integer(0));
    }
  }
  return ids;
}

}  // namespace

std::size_t GalleryStore::older_templates() const {
  return older_ids(impl_->db).size();
}

std::size_t GalleryStore::upgrade_templates() {
  const sqlite::Database& db = impl_->db;
  sqlite::Transaction tx(db);
  // The ids first: rows are not rewritten under a statement that is stepping over them.
  const std::vector<std::int64_t> ids = older_ids(db);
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
    const Template t = deserialize_template(blob, name);
    read.reset();
    const std::string now = serialize_template(t);
    // What is written must read back as itself, or nothing is.
    if (serialize_template(deserialize_template(now, name + " (rewritten)")) != now) {
      throw Error(ErrorKind::kInternal, name + ": the rewritten template does not read back");
    }
    update.bind(1, id).bind_blob(2, now).bind(3, std::int64_t{crc32(now)});
    update.run();
    update.reset();
  }
  tx.commit();
  return ids.size();
}

}  // namespace mpuface
