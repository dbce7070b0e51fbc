#include "store/gallery_schema.hpp"

#include <array>
#include <charconv>
#include <system_error>

#include "mpuface/error.hpp"
#include "store/gallery_store.hpp"

namespace mpuface::gallery_schema {

namespace {

constexpr const char* kApplication = "mpuface-gallery";

// Version 1, as every gallery was first created; later versions are migrations from it.
constexpr const char* kSchemaV1 = R"sql(
CREATE TABLE meta(key TEXT PRIMARY KEY, value TEXT);
CREATE TABLE subjects(id INTEGER PRIMARY KEY, label TEXT UNIQUE NOT NULL, created TEXT NOT NULL);
CREATE TABLE templates(id INTEGER PRIMARY KEY,
                       subject_id INTEGER NOT NULL REFERENCES subjects(id) ON DELETE CASCADE,
                       blob BLOB NOT NULL, checksum INTEGER NOT NULL, created TEXT NOT NULL,
                       source_name TEXT);
CREATE INDEX templates_subject ON templates(subject_id);
CREATE TABLE scans(template_id INTEGER PRIMARY KEY REFERENCES templates(id) ON DELETE CASCADE,
                   ply BLOB NOT NULL, points INTEGER, checksum INTEGER);
)sql";

struct Column {
  const char* name;
  const char* type;
};

// Version 2: the acquisition quality of the enrolled scan, in this order everywhere.
constexpr std::array<Column, kQualityColumnCount> kQualityColumns{{
    {"landmark_method", "TEXT"},
    {"landmark_confidence", "REAL"},
    {"fallback_used", "INTEGER"},
    {"face_located", "INTEGER"},
    {"location_confidence", "REAL"},
    {"spacing_mm", "REAL"},
    {"depth_step_mm", "REAL"},
    {"noise_mm", "REAL"},
    {"scan_points", "INTEGER"},
    {"weak", "INTEGER"},
}};

[[noreturn]] void not_a_gallery(const std::string& file) {
  throw Error(ErrorKind::kUsage, file + " is not an mpuface gallery");
}

std::int64_t schema_objects(const sqlite::Database& db) {
  auto st = db.prepare("SELECT count(*) FROM sqlite_master");
  return st.step() ? st.integer(0) : 0;
}

void set_version(const sqlite::Database& db, int v) {
  db.prepare("UPDATE meta SET value = ?1 WHERE key = 'schema_version'")
      .bind(1, std::to_string(v))
      .run();
}

}  // namespace

std::string meta_value(const sqlite::Database& db, const std::string& key) {
  auto st = db.prepare("SELECT value FROM meta WHERE key = ?1");
  st.bind(1, key);
  return st.step() ? st.text(0) : std::string();
}

void set_meta_value(const sqlite::Database& db, const std::string& key, const std::string& value) {
  db.prepare("INSERT OR REPLACE INTO meta(key, value) VALUES (?1, ?2)")
      .bind(1, key)
      .bind(2, value)
      .run();
}

double meta_real(const sqlite::Database& db, const std::string& key) {
  const std::string text = meta_value(db, key);
  if (text.empty()) return 0;
  double v = 0;
  const auto r = std::from_chars(text.data(), text.data() + text.size(), v);
  if (r.ec != std::errc() || r.ptr != text.data() + text.size()) {
    throw Error(ErrorKind::kParse,
                db.file() + ": meta '" + key + "' is not a number ('" + text + "')");
  }
  return v;
}

std::string real_text(double v) {
  char buffer[64];
  const auto r = std::to_chars(buffer, buffer + sizeof buffer, v);  // shortest round trip
  return std::string(buffer, r.ptr);
}

int version(const sqlite::Database& db) {
  const std::string& file = db.file();
  const std::string text = meta_value(db, "schema_version");
  int schema = 0;
  const auto r = std::from_chars(text.data(), text.data() + text.size(), schema);
  if (r.ec != std::errc() || r.ptr != text.data() + text.size() || schema < 1) {
    throw Error(ErrorKind::kUsage,
                file + " is not an mpuface gallery (schema_version '" + text + "')");
  }
  if (schema > kGallerySchemaVersion) {
    throw Error(ErrorKind::kUsage, file + " was written by a newer mpuface (schema " +
                                       std::to_string(schema) + " > " +
                                       std::to_string(kGallerySchemaVersion) + ")");
  }
  return schema;
}

void open(const sqlite::Database& db, bool create) {
  const std::string& file = db.file();
  if (!db.is_database()) not_a_gallery(file);
  if (create && schema_objects(db) == 0) {
    db.exec("PRAGMA journal_mode = WAL");
    sqlite::Transaction tx(db);
    if (schema_objects(db) == 0) {  // no other process created it meanwhile
      db.exec(kSchemaV1);
      db.exec("INSERT INTO meta(key, value) VALUES ('application', '" + std::string(kApplication) +
              "'), ('schema_version', '1')");
      migrate(db);
    }
    tx.commit();
  }
  if (!db.has_table("meta") || meta_value(db, "application") != kApplication) {
    not_a_gallery(file);
  }
  (void)version(db);
}

void migrate(const sqlite::Database& db) {
  const int from = version(db);
  if (from < 2) {
    for (const Column& c : kQualityColumns) {
      db.exec(std::string("ALTER TABLE templates ADD COLUMN ") + c.name + " " + c.type);
    }
    set_version(db, 2);
  }
  if (from < 3) {
    // Version 3: the source scan's hash (hex FNV-1a 64, bake/template.hpp's source_hash), so that
    // enrolling a scan twice is found without decoding blobs. Older rows keep NULL; their hash is
    // in the blob's meta and GalleryStore::find_source reads it there.
    db.exec("ALTER TABLE templates ADD COLUMN source_hash TEXT");
    db.exec("CREATE INDEX templates_source ON templates(subject_id, source_hash)");
    set_version(db, 3);
  }
  if (from < 4) {
    // Version 4: score normalisation (identify/score_norm.hpp). `cohort` holds at most one probe
    // a subject (the upper-face crop of its enrolled scan, PLY), removed with its subject;
    // `template_norms` each template's score statistics against the cohort, removed with it;
    // meta keys cohort_scale_mean / cohort_scale_sd / cohort_matcher describe the cohort.
    db.exec(
        "CREATE TABLE cohort(subject_id INTEGER PRIMARY KEY REFERENCES subjects(id) "
        "ON DELETE CASCADE, probe BLOB NOT NULL, checksum INTEGER NOT NULL)");
    db.exec(
        "CREATE TABLE template_norms(template_id INTEGER PRIMARY KEY REFERENCES templates(id) "
        "ON DELETE CASCADE, mean REAL NOT NULL, sd REAL NOT NULL, members INTEGER NOT NULL)");
    set_version(db, 4);
  }
}

std::string quality_select(int schema) {
  std::string out;
  for (const Column& c : kQualityColumns) {
    out += out.empty() ? "" : ", ";
    out += schema >= 2 ? std::string("t.") + c.name : std::string("NULL");
  }
  return out;
}

std::string quality_insert_columns() {
  std::string out;
  for (const Column& c : kQualityColumns) out += std::string(out.empty() ? "" : ", ") + c.name;
  return out;
}

void bind_quality(sqlite::Statement& st, int first, const AcquisitionQuality& q) {
  st.bind(first, q.landmark_method);
  st.bind_real(first + 1, q.landmark_confidence);
  st.bind(first + 2, std::int64_t{q.fallback_used});
  st.bind(first + 3, std::int64_t{q.face_located});
  st.bind_real(first + 4, q.location_confidence);
  st.bind_real(first + 5, q.spacing_mm);
  st.bind_real(first + 6, q.depth_step_mm);
  st.bind_real(first + 7, q.noise_mm);
  st.bind(first + 8, static_cast<std::int64_t>(q.points));
  st.bind(first + 9, std::int64_t{q.weak});
}

std::optional<AcquisitionQuality> read_quality(const sqlite::Statement& st, int first) {
  if (st.is_null(first)) return std::nullopt;
  AcquisitionQuality q;
  q.landmark_method = st.text(first);
  q.landmark_confidence = st.real(first + 1);
  q.fallback_used = st.integer(first + 2) != 0;
  q.face_located = st.integer(first + 3) != 0;
  q.location_confidence = st.real(first + 4);
  q.spacing_mm = st.real(first + 5);
  q.depth_step_mm = st.real(first + 6);
  q.noise_mm = st.real(first + 7);
  q.points = static_cast<std::size_t>(st.integer(first + 8));
  q.weak = st.integer(first + 9) != 0;
  return q;
}

}  // namespace mpuface::gallery_schema
