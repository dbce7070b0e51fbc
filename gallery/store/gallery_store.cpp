// The gallery store on SQLite. WAL journal, synchronous = FULL: a commit returns only after the
// WAL is on disk, so an acknowledged enrollment survives a killed process and a power loss; the
// cost, one fsync an enrollment, is small next to baking the template.
#include "store/gallery_store.hpp"

#include <charconv>
#include <cstdio>
#include <optional>
#include <system_error>

#include "mpuface/error.hpp"
#include "mpuface/scan_io.hpp"
#include "store/gallery_schema.hpp"
#include "store/gallery_store_impl.hpp"
#include "store/sqlite_db.hpp"

namespace mpuface {

namespace {

constexpr const char* kNow = "strftime('%Y-%m-%dT%H:%M:%SZ', 'now')";

// Columns 0-6 as read_row() reads them, 7-16 the quality (NULLs in a version 1 file), then 17:
// the blob where asked for.
constexpr int kQualityColumn = 7;
constexpr int kBlobColumn = kQualityColumn + gallery_schema::kQualityColumnCount;

std::string template_query(const sqlite::Database& db, bool with_blob) {
  return std::string(
             "SELECT t.id, t.subject_id, s.label, ifnull(t.source_name, ''), t.created, "
             "t.checksum, length(t.blob), ") +
         gallery_schema::quality_select(gallery_schema::version(db)) +
         (with_blob ? ", t.blob" : "") +
         " FROM templates t JOIN subjects s ON s.id = t.subject_id ORDER BY t.id";
}

TemplateRow read_row(const sqlite::Statement& st) {
  TemplateRow row;
  row.id = st.integer(0);
  row.subject_id = st.integer(1);
  row.subject = st.text(2);
  row.source_name = st.text(3);
  row.created = st.text(4);
  row.checksum = static_cast<std::uint32_t>(st.integer(5));
  row.bytes = static_cast<std::size_t>(st.integer(6));
  row.quality = gallery_schema::read_quality(st, kQualityColumn);
  return row;
}

std::string hex(std::uint32_t v) {
  char buffer[16];
  const auto r = std::to_chars(buffer, buffer + sizeof buffer, v, 16);
  return "0x" + std::string(buffer, r.ptr);
}

// The source_hash column's text: 16 lower-case hex digits.
std::string hex_hash(std::uint64_t v) {
  char buffer[17];
  std::snprintf(buffer, sizeof buffer, "%016llx", static_cast<unsigned long long>(v));
  return buffer;
}

// The next id of `table`, never one given before: past the highest id there and past every id
// this gallery gave (meta `key`, kept from schema 4 on; galleries written before may reuse ids
// of rows deleted before they were upgraded, never after). Advanced by take_id in the caller's
// transaction.
std::int64_t next_id(const sqlite::Database& db, const std::string& table, const std::string& key) {
  auto st = db.prepare(
      "SELECT max(ifnull((SELECT CAST(value AS INTEGER) FROM meta WHERE key = ?1), "
      "1), ifnull((SELECT max(id) FROM " +
      table + "), 0) + 1)");
  st.bind(1, key);
  return st.step() ? st.integer(0) : 1;
}

void take_id(const sqlite::Database& db, const std::string& key, std::int64_t id) {
  gallery_schema::set_meta_value(db, key, std::to_string(id + 1));
}

std::optional<std::int64_t> subject_id(const sqlite::Database& db, const std::string& label) {
  auto st = db.prepare("SELECT id FROM subjects WHERE label = ?1");
  st.bind(1, label);
  if (!st.step()) return std::nullopt;
  return st.integer(0);
}

}  // namespace

GalleryStore::GalleryStore(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
GalleryStore::~GalleryStore() = default;
GalleryStore::GalleryStore(GalleryStore&&) noexcept = default;
GalleryStore& GalleryStore::operator=(GalleryStore&&) noexcept = default;

const std::filesystem::path& GalleryStore::path() const {
  return impl_->path;
}

const std::optional<GalleryMigration>& GalleryStore::migration() const {
  return impl_->migration;
}

std::int64_t GalleryStore::data_version() const {
  auto st = impl_->db.prepare("PRAGMA data_version");
  return st.step() ? st.integer(0) : 0;
}

GalleryStore GalleryStore::open(const std::filesystem::path& path, bool create) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (!create && !std::filesystem::exists(status)) {
    throw Error(ErrorKind::kIo, path.string() + ": no such gallery");
  }
  if (std::filesystem::is_directory(status)) {
    throw Error(ErrorKind::kIo, path.string() + ": is a directory, not a gallery");
  }
  sqlite::Database db(path, create);
  gallery_schema::open(db, create);
  // An older schema is brought up to date on open, after a copy of the file as it was
  // (G.db.schemaN.bak). Where the copy or the migration cannot be written (a read-only file),
  // the gallery is read as it is: every reader here handles the older versions.
  std::optional<GalleryMigration> migration;
  const int from = gallery_schema::version(db);
  if (from < kGallerySchemaVersion) {
    try {
      std::filesystem::path backup = path;
      backup += ".schema" + std::to_string(from) + ".bak";
      for (int n = 1; std::filesystem::exists(backup); ++n) {
        backup = path;
        backup += ".schema" + std::to_string(from) + "." + std::to_string(n) + ".bak";
      }
      {
        const sqlite::Database copy(backup, true);
        sqlite::copy_database(db, copy);
      }
      sqlite::Transaction tx(db);
      gallery_schema::migrate(db);
      tx.commit();
      migration = GalleryMigration{from, backup};
    } catch (const Error&) {
      // left as it was: read-only, or out of space
    }
  }
  db.exec("PRAGMA journal_mode = WAL");
  db.exec("PRAGMA foreign_keys = ON");
  db.exec("PRAGMA synchronous = FULL");
  // Erasure is real: freed pages are overwritten with zeros (a removed subject's templates and
  // scans do not stay readable in the file), and remove_subject checkpoints the WAL.
  db.exec("PRAGMA secure_delete = ON");
  return GalleryStore(std::make_unique<Impl>(Impl{path, std::move(db), migration}));
}

std::int64_t GalleryStore::enroll(const std::string& subject, const Template& t,
                                  const Scan& registered,
                                  const std::optional<AcquisitionQuality>& quality,
                                  bool replace_subject, const std::optional<CohortStats>& norm) {
  const sqlite::Database& db = impl_->db;
  if (subject.empty()) throw Error(ErrorKind::kUsage, "enroll: the subject label is empty");
  // Everything that can fail outside SQLite happens before the transaction.
  validate_scan(registered, "registered scan of '" + subject + "'");
  const std::string blob = serialize_template(t);
  const std::string ply = format_scan(registered, ScanFormat::kPly);

  sqlite::Transaction tx(db);
  gallery_schema::migrate(db);  // an older gallery gains the quality columns
  if (!subject_id(db, subject)) {
    const std::int64_t new_subject = next_id(db, "subjects", "next_subject_id");
    auto add_subject = db.prepare(std::string("INSERT INTO subjects(id, label, created) ") +
                                  "VALUES (?1, ?2, " + kNow + ")");
    add_subject.bind(1, new_subject).bind(2, subject).run();
    take_id(db, "next_subject_id", new_subject);
  }
  const auto sid = subject_id(db, subject);
  if (!sid) throw Error(ErrorKind::kInternal, "enroll: subject row missing");
  if (replace_subject) {
    db.prepare("DELETE FROM templates WHERE subject_id = ?1").bind(1, *sid).run();  // cascades
  }

  std::string params;
  for (int i = 0; i < gallery_schema::kQualityColumnCount; ++i) {
    params += ", ?" + std::to_string(7 + i);
  }
  const std::int64_t new_template = next_id(db, "templates", "next_template_id");
  auto add_template = db.prepare(
      "INSERT INTO templates(subject_id, blob, checksum, created, source_name, source_hash, id, " +
      gallery_schema::quality_insert_columns() + ") VALUES (?1, ?2, ?3, " + kNow + ", ?4, ?5, ?6" +
      params + ")");
  add_template.bind(1, *sid).bind_blob(2, blob).bind(3, std::int64_t{crc32(blob)});
  add_template.bind(4, t.meta.source_name).bind(5, hex_hash(t.meta.source_hash));
  add_template.bind(6, new_template);
  if (quality) gallery_schema::bind_quality(add_template, 7, *quality);  // else NULLs
  add_template.run();
  const std::int64_t template_id = new_template;
  take_id(db, "next_template_id", template_id);

  auto add_scan =
      db.prepare("INSERT INTO scans(template_id, ply, points, checksum) VALUES (?1, ?2, ?3, ?4)");
  add_scan.bind(1, template_id).bind_blob(2, ply);
  add_scan.bind(3, static_cast<std::int64_t>(registered.points.size()));
  add_scan.bind(4, std::int64_t{crc32(ply)}).run();
  if (norm) {
    auto add_norm = db.prepare(
        "INSERT INTO template_norms(template_id, mean, sd, members) VALUES (?1, ?2, ?3, ?4)");
    add_norm.bind(1, template_id).bind_real(2, norm->mean).bind_real(3, norm->sd);
    add_norm.bind(4, static_cast<std::int64_t>(norm->members)).run();
  }
  tx.commit();
  return template_id;
}

std::vector<SubjectRow> GalleryStore::subjects() const {
  auto st = impl_->db.prepare(
      "SELECT s.id, s.label, s.created, count(t.id) FROM subjects s "
      "LEFT JOIN templates t ON t.subject_id = s.id GROUP BY s.id ORDER BY s.id");
  std::vector<SubjectRow> rows;
  while (st.step()) {
    rows.push_back(
        {st.integer(0), st.text(1), st.text(2), static_cast<std::size_t>(st.integer(3))});
  }
  return rows;
}

std::vector<TemplateRow> GalleryStore::templates() const {
  auto st = impl_->db.prepare(template_query(impl_->db, false));
  std::vector<TemplateRow> rows;
  while (st.step()) rows.push_back(read_row(st));
  return rows;
}

CheckReport GalleryStore::check() const {
  const sqlite::Database& db = impl_->db;
  CheckReport report;
  auto quick = db.prepare("PRAGMA quick_check");
  while (quick.step()) {
    if (quick.text(0) != "ok") report.problems.push_back("database: " + quick.text(0));
  }
  auto fk = db.prepare("PRAGMA foreign_key_check");
  while (fk.step()) {
    report.problems.push_back("database: " + fk.text(0) + " row " + std::to_string(fk.integer(1)) +
                              " refers to a missing " + fk.text(2) + " row");
  }
  auto st = db.prepare(template_query(db, true));
  while (st.step()) {
    const TemplateRow row = read_row(st);
    const std::string_view blob = st.blob(kBlobColumn);
    const std::string name = "template " + std::to_string(row.id) + " (" + row.subject + ")";
    ++report.templates;
    const std::uint32_t actual = crc32(blob);
    if (actual != row.checksum) {
      report.problems.push_back(name + ": checksum mismatch (stored " + hex(row.checksum) +
                                ", computed " + hex(actual) + ")");
    }
    try {
      (void)deserialize_template(blob, name);
    } catch (const Error& e) {
      report.problems.push_back(e.what());  // names the template
    }
  }
  auto scans = db.prepare(
      "SELECT t.id, s.label, c.ply, c.points, c.checksum FROM templates t "
      "JOIN subjects s ON s.id = t.subject_id LEFT JOIN scans c ON c.template_id = t.id "
      "ORDER BY t.id");
  while (scans.step()) {
    const std::string name =
        "scan of template " + std::to_string(scans.integer(0)) + " (" + scans.text(1) + ")";
    if (scans.is_null(2)) {
      report.problems.push_back(name + ": missing");
      continue;
    }
    ++report.scans;
    const std::string_view ply = scans.blob(2);
    const std::uint32_t actual = crc32(ply);
    if (!scans.is_null(4) && actual != static_cast<std::uint32_t>(scans.integer(4))) {
      report.problems.push_back(name + ": checksum mismatch (stored " +
                                hex(static_cast<std::uint32_t>(scans.integer(4))) + ", computed " +
                                hex(actual) + ")");
    }
    try {
      const Scan scan = parse_scan(ply, ScanFormat::kPly, name);
      if (!scans.is_null(3) && static_cast<std::int64_t>(scan.points.size()) != scans.integer(3)) {
        report.problems.push_back(name + ": " + std::to_string(scan.points.size()) +
                                  " points, expected " + std::to_string(scans.integer(3)));
      }
    } catch (const Error& e) {
      report.problems.push_back(e.what());  // names the scan
    }
  }
  return report;
}

std::optional<std::int64_t> GalleryStore::find_source(const std::string& subject,
                                                      std::uint64_t source_hash) const {
  const sqlite::Database& db = impl_->db;
  const auto sid = subject_id(db, subject);
  if (!sid) return std::nullopt;
  if (gallery_schema::version(db) >= 3) {
    auto st =
        db.prepare("SELECT min(id) FROM templates WHERE subject_id = ?1 AND source_hash = ?2");
    st.bind(1, *sid).bind(2, hex_hash(source_hash));
    if (st.step() && !st.is_null(0)) return st.integer(0);
  }
  // Templates without the column's value (enrolled before schema 3): their blobs know.
  auto old = db.prepare(gallery_schema::version(db) >= 3
                            ? "SELECT id, blob FROM templates WHERE subject_id = ?1 AND "
                              "source_hash IS NULL ORDER BY id"
                            : "SELECT id, blob FROM templates WHERE subject_id = ?1 ORDER BY id");
  old.bind(1, *sid);
  while (old.step()) {
    const std::string name = impl_->path.string() + ": template " + std::to_string(old.integer(0));
    if (deserialize_template(old.blob(1), name).meta.source_hash == source_hash) {
      return old.integer(0);
    }
  }
  return std::nullopt;
}

void GalleryStore::backup(const std::filesystem::path& dest) const {
  if (std::filesystem::exists(dest)) {
    throw Error(ErrorKind::kUsage, dest.string() + " exists: a backup never overwrites a file");
  }
  std::filesystem::path partial = dest;
  partial += ".partial";
  std::filesystem::remove(partial);
  {
    const sqlite::Database out(partial, true);
    sqlite::copy_database(impl_->db, out);
  }
  const CheckReport report = GalleryStore::open(partial, false).check();
  if (!report.ok()) {
    std::filesystem::remove(partial);
    throw Error(ErrorKind::kIo,
                dest.string() + ": the copy fails its check (" + report.problems.front() + ")");
  }
  std::filesystem::rename(partial, dest);
}

void GalleryStore::restore_from(const std::filesystem::path& source) {
  const GalleryStore from = GalleryStore::open(source, false);  // a gallery this mpuface reads
  const CheckReport report = from.check();
  if (!report.ok()) {
    throw Error(ErrorKind::kParse, source.string() + ": not restored, it fails its check (" +
                                       report.problems.front() + ")");
  }
  sqlite::copy_database(from.impl_->db, impl_->db);
}

std::size_t GalleryStore::remove_subject(const std::string& subject) {
  const sqlite::Database& db = impl_->db;
  sqlite::Transaction tx(db);
  const auto id = subject_id(db, subject);
  if (!id) return 0;  // the transaction rolls back: nothing was written
  db.prepare("DELETE FROM templates WHERE subject_id = ?1").bind(1, *id).run();  // scans cascade
  const auto removed = static_cast<std::size_t>(db.changes());
  db.prepare("DELETE FROM subjects WHERE id = ?1").bind(1, *id).run();
  tx.commit();
  // The WAL still holds the pages as they were before the delete: copied back into the file and
  // truncated. Best effort: a reader's open snapshot can keep some frames until a later one.
  db.exec("PRAGMA wal_checkpoint(TRUNCATE)");
  return removed;
}

std::vector<GalleryStore::Loaded> GalleryStore::load_templates() const {
  auto st = impl_->db.prepare(template_query(impl_->db, true));
  std::vector<Loaded> out;
  while (st.step()) {
    TemplateRow row = read_row(st);
    const std::string_view blob = st.blob(kBlobColumn);
    const std::string name = impl_->path.string() + ": template " + std::to_string(row.id);
    if (crc32(blob) != row.checksum) throw_parse(name, "checksum mismatch");
    Template tmpl = deserialize_template(blob, name);
    out.push_back({std::move(row), std::move(tmpl), template_format_version(blob)});
  }
  return out;
}

Template GalleryStore::load_template(std::int64_t template_id,
                                     std::uint32_t* format_version) const {
  auto st = impl_->db.prepare("SELECT blob, checksum FROM templates WHERE id = ?1");
  st.bind(1, template_id);
  const std::string name = impl_->path.string() + ": template " + std::to_string(template_id);
  if (!st.step()) throw Error(ErrorKind::kUsage, name + ": no such template");
  const std::string_view blob = st.blob(0);
  if (crc32(blob) != static_cast<std::uint32_t>(st.integer(1))) {
    throw_parse(name, "checksum mismatch");
  }
  if (format_version) *format_version = template_format_version(blob);
  return deserialize_template(blob, name);
}

Scan GalleryStore::load_scan(std::int64_t template_id) const {
  auto st = impl_->db.prepare("SELECT ply FROM scans WHERE template_id = ?1");
  st.bind(1, template_id);
  const std::string name = impl_->path.string() + ": template " + std::to_string(template_id);
  if (!st.step()) throw Error(ErrorKind::kUsage, name + ": no such template (or it has no scan)");
  return parse_scan(st.blob(0), ScanFormat::kPly, name + " scan");
}

}  // namespace mpuface
