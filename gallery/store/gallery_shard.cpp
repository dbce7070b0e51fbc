// Sharding a gallery by subject and merging shards back (gallery_shard.hpp). A shard is a
// consistent copy of the gallery (SQLite's online backup) from which the other parts' subjects
// are deleted: template ids, blobs, checksums, scans, each template's cohort statistics, the
// cohort's scale and the calibration stay exactly as they were.
#include "store/gallery_shard.hpp"

#include <algorithm>
#include <set>
#include <string>

#include "bake/template.hpp"
#include "mpuface/error.hpp"
#include "store/gallery_schema.hpp"
#include "store/gallery_store_impl.hpp"

namespace mpuface {

namespace {

// New ids of shard `part` start this far apart, so that enrollments into different shards never
// take the same template or subject id (2^32 ids a shard; int64 ids).
constexpr std::int64_t kShardIdBlock = std::int64_t{1} << 32;

const char* const kShardKeys[] = {"shard_part", "shard_parts"};

std::int64_t meta_int(const sqlite::Database& db, const std::string& key) {
  const std::string v = gallery_schema::meta_value(db, key);
  return v.empty() ? 0 : std::stoll(v);
}

std::int64_t max_id(const sqlite::Database& db, const std::string& table) {
  auto st = db.prepare("SELECT ifnull(max(id), 0) FROM " + table);
  return st.step() ? st.integer(0) : 0;
}

}  // namespace

std::size_t shard_of(const std::string& subject, std::size_t parts) {
  if (parts == 0) throw Error(ErrorKind::kUsage, "shard_of: zero parts");
  return static_cast<std::size_t>(fnv1a64(subject) % parts);
}

std::filesystem::path shard_path(const std::filesystem::path& out_dir, const std::string& stem,
                                 std::size_t part, std::size_t parts) {
  return out_dir / (stem + "." + std::to_string(part) + "-of-" + std::to_string(parts) + ".db");
}

std::optional<ShardTag> GalleryStore::shard_tag() const {
  const std::int64_t parts = meta_int(impl_->db, "shard_parts");
  if (parts <= 0) return std::nullopt;
  return ShardTag{static_cast<std::size_t>(meta_int(impl_->db, "shard_part")),
                  static_cast<std::size_t>(parts)};
}

void GalleryStore::keep_shard(std::size_t part, std::size_t parts) {
  if (parts == 0 || part >= parts) {
    throw Error(ErrorKind::kUsage, "shard " + std::to_string(part) + " of " +
                                       std::to_string(parts) + ": no such part");
  }
  const sqlite::Database& db = impl_->db;
  sqlite::Transaction tx(db);
  gallery_schema::migrate(db);
  std::vector<std::int64_t> drop;
  for (const SubjectRow& s : subjects()) {
    if (shard_of(s.label, parts) != part) drop.push_back(s.id);
  }
  for (const std::int64_t id : drop) {
    // Templates first: scans and statistics cascade with them, the cohort probe with the subject.
    db.prepare("DELETE FROM templates WHERE subject_id = ?1").bind(1, id).run();
    db.prepare("DELETE FROM subjects WHERE id = ?1").bind(1, id).run();
  }
  for (const auto& [table, key] :
       {std::pair<std::string, std::string>{"templates", "next_template_id"},
        {"subjects", "next_subject_id"}}) {
    // Ids the whole gallery had given out stay taken in every shard; shard `part` takes new ones
    // from its own block.
    const std::int64_t next = std::max({meta_int(db, key), max_id(db, table) + 1, std::int64_t{1}});
    const std::int64_t base = (next + kShardIdBlock - 1) / kShardIdBlock * kShardIdBlock;
    gallery_schema::set_meta_value(
        db, key, std::to_string(base + static_cast<std::int64_t>(part) * kShardIdBlock + 1));
  }
  gallery_schema::set_meta_value(db, "shard_part", std::to_string(part));
  gallery_schema::set_meta_value(db, "shard_parts", std::to_string(parts));
  tx.commit();
  db.exec("PRAGMA wal_checkpoint(TRUNCATE)");
  db.exec("VACUUM");  // the other parts' biometric data out of the file, and the file smaller
}

void GalleryStore::absorb_shard(const std::filesystem::path& shard) {
  const sqlite::Database& db = impl_->db;
  {
    const GalleryStore from = GalleryStore::open(shard, false);  // migrated to this schema
    const CheckReport report = from.check();
    if (!report.ok()) {
      throw Error(ErrorKind::kParse, shard.string() + ": not merged, it fails its check (" +
                                         report.problems.front() + ")");
    }
  }
  auto attach = db.prepare("ATTACH DATABASE ?1 AS shard");
  attach.bind(1, shard.string()).run();
  struct Detach {
    const sqlite::Database& db;
    ~Detach() {
      try {
        db.exec("DETACH DATABASE shard");
      } catch (...) {  // best effort: the connection closes soon after
      }
    }
  } detach{db};
  sqlite::Transaction tx(db);
  gallery_schema::migrate(db);
  // The same subject or template id in two shards: merged twice, or not shards of one gallery.
  for (const auto& [table, what] :
       {std::pair<std::string, std::string>{"subjects", "subject"}, {"templates", "template id"}}) {
    auto clash = db.prepare(
        "SELECT " + std::string(table == "subjects" ? "m.label" : "m.id") + " FROM main." + table +
        " m JOIN shard." + table + " s ON " +
        (table == "subjects" ? "m.label = s.label OR m.id = s.id" : "m.id = s.id") + " LIMIT 1");
    if (clash.step()) {
      throw Error(ErrorKind::kUsage,
                  shard.string() + ": " + what + " '" + clash.text(0) +
                      "' is in the merged gallery already (the same shard twice, or shards of "
                      "different galleries)");
    }
  }
  for (const char* table : {"subjects", "templates", "scans", "cohort", "template_norms"}) {
    db.exec(std::string("INSERT INTO main.") + table + " SELECT * FROM shard." + table);
  }
  for (const char* key : {"next_template_id", "next_subject_id"}) {
    const std::string theirs = [&] {
      auto st = db.prepare("SELECT value FROM shard.meta WHERE key = ?1");
      st.bind(1, std::string(key));
      return st.step() ? st.text(0) : std::string();
    }();
    const std::int64_t next =
        std::max<std::int64_t>(meta_int(db, key), theirs.empty() ? 0 : std::stoll(theirs));
    gallery_schema::set_meta_value(db, key, std::to_string(next));
  }
  tx.commit();
}

void GalleryStore::clear_shard_tag() {
  const sqlite::Database& db = impl_->db;
  sqlite::Transaction tx(db);
  for (const char* key : kShardKeys) {
    db.prepare("DELETE FROM meta WHERE key = ?1").bind(1, std::string(key)).run();
  }
  tx.commit();
}

std::vector<ShardSummary> shard_gallery(const std::filesystem::path& gallery, std::size_t parts,
                                        const std::filesystem::path& out_dir) {
  if (parts < 1) throw Error(ErrorKind::kUsage, "gallery shard: --parts must be at least 1");
  const GalleryStore source = GalleryStore::open(gallery, false);
  if (const auto tag = source.shard_tag()) {
    throw Error(ErrorKind::kUsage, gallery.string() + " is shard " + std::to_string(tag->part) +
                                       " of " + std::to_string(tag->parts) +
                                       ": merge the shards first (`mpuface gallery merge`)");
  }
  std::filesystem::create_directories(out_dir);
  const std::string stem = gallery.stem().string();
  std::vector<ShardSummary> out;
  for (std::size_t part = 0; part < parts; ++part) {
    const std::filesystem::path dest = shard_path(out_dir, stem, part, parts);
    source.backup(dest);  // refuses an existing file
    GalleryStore shard = GalleryStore::open(dest, false);
    shard.keep_shard(part, parts);
    ShardSummary s;
    s.path = dest;
    s.part = part;
    for (const SubjectRow& row : shard.subjects()) {
      ++s.subjects;
      s.templates += row.templates;
    }
    out.push_back(std::move(s));
  }
  return out;
}

void check_shard_set(const std::vector<std::filesystem::path>& files, const std::string& what) {
  std::set<std::size_t> seen;
  std::size_t parts = 0;
  for (const std::filesystem::path& p : files) {
    const auto tag = GalleryStore::open(p, false).shard_tag();
    if (!tag) throw Error(ErrorKind::kUsage, p.string() + " is not a shard (`gallery shard`)");
    if (parts == 0) parts = tag->parts;
    if (tag->parts != parts || !seen.insert(tag->part).second) {
      throw Error(ErrorKind::kUsage, p.string() + ": shard " + std::to_string(tag->part) + " of " +
                                         std::to_string(tag->parts) + " does not fit the others");
    }
  }
  if (seen.size() != parts) {
    throw Error(ErrorKind::kUsage, what + ": " + std::to_string(seen.size()) + " of " +
                                       std::to_string(parts) + " shards; every part is needed");
  }
}

ShardSummary merge_shards(const std::vector<std::filesystem::path>& shards,
                          const std::filesystem::path& out) {
  if (shards.empty()) throw Error(ErrorKind::kUsage, "gallery merge: no shards given");
  if (std::filesystem::exists(out)) {
    throw Error(ErrorKind::kUsage, out.string() + " exists: a merge never overwrites a file");
  }
  check_shard_set(shards, "gallery merge");
  std::filesystem::path partial = out;
  partial += ".partial";
  std::filesystem::remove(partial);
  GalleryStore::open(shards.front(), false).backup(partial);
  {
    GalleryStore merged = GalleryStore::open(partial, false);
    for (std::size_t i = 1; i < shards.size(); ++i) merged.absorb_shard(shards[i]);
    merged.clear_shard_tag();
    const CheckReport report = merged.check();
    if (!report.ok()) {
      throw Error(ErrorKind::kInternal, partial.string() + ": the merge fails its check (" +
                                            report.problems.front() + ")");
    }
  }
  std::filesystem::rename(partial, out);
  ShardSummary s;
  s.path = out;
  s.part = 0;
  for (const SubjectRow& row : GalleryStore::open(out, false).subjects()) {
    ++s.subjects;
    s.templates += row.templates;
  }
  return s;
}

}  // namespace mpuface
