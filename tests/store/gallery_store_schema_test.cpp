// The gallery's schema versions (store/gallery_schema.hpp): a gallery written by the first
// version (no quality columns) is migrated when opened, after a copy of it as it was, and lists,
// loads and checks with no quality; a read-only one is read as it is; the quality of new
// templates round-trips.
#include <string>

#include <unistd.h>

#include "bake/template.hpp"
#include "mpuface/scan_io.hpp"
#include "store/gallery_store.hpp"
#include "store/sqlite_db.hpp"
#include "test_util.hpp"

namespace mpuface {
namespace {

using testing::temp_dir;

// The schema of version 1 as galleries were written with it, frozen here.
constexpr const char* kVersion1Schema = R"sql(
CREATE TABLE meta(key TEXT PRIMARY KEY, value TEXT);
CREATE TABLE subjects(id INTEGER PRIMARY KEY, label TEXT UNIQUE NOT NULL, created TEXT NOT NULL);
CREATE TABLE templates(id INTEGER PRIMARY KEY,
                       subject_id INTEGER NOT NULL REFERENCES subjects(id) ON DELETE CASCADE,
                       blob BLOB NOT NULL, checksum INTEGER NOT NULL, created TEXT NOT NULL,
                       source_name TEXT);
CREATE INDEX templates_subject ON templates(subject_id);
CREATE TABLE scans(template_id INTEGER PRIMARY KEY REFERENCES templates(id) ON DELETE CASCADE,
                   ply BLOB NOT NULL, points INTEGER, checksum INTEGER);
INSERT INTO meta(key, value) VALUES ('application', 'mpuface-gallery'), ('schema_version', '1');
)sql";

// The schema of version 4 as this mpuface writes it, frozen here: later versions must keep
// opening such a file (the test at the end).
constexpr const char* kVersion4Schema = R"sql(
CREATE TABLE meta(key TEXT PRIMARY KEY, value TEXT);
CREATE TABLE subjects(id INTEGER PRIMARY KEY, label TEXT UNIQUE NOT NULL, created TEXT NOT NULL);
CREATE TABLE templates(id INTEGER PRIMARY KEY,
                       subject_id INTEGER NOT NULL REFERENCES subjects(id) ON DELETE CASCADE,
                       blob BLOB NOT NULL, checksum INTEGER NOT NULL, created TEXT NOT NULL,
                       source_name TEXT, landmark_method TEXT, landmark_confidence REAL,
                       fallback_used INTEGER, face_located INTEGER, location_confidence REAL,
                       spacing_mm REAL, depth_step_mm REAL, noise_mm REAL, scan_points INTEGER,
                       weak INTEGER, source_hash TEXT);
CREATE INDEX templates_subject ON templates(subject_id);
CREATE TABLE scans(template_id INTEGER PRIMARY KEY REFERENCES templates(id) ON DELETE CASCADE,
                   ply BLOB NOT NULL, points INTEGER, checksum INTEGER);
CREATE INDEX templates_source ON templates(subject_id, source_hash);
CREATE TABLE cohort(subject_id INTEGER PRIMARY KEY REFERENCES subjects(id) ON DELETE CASCADE,
                    probe BLOB NOT NULL, checksum INTEGER NOT NULL);
CREATE TABLE template_norms(template_id INTEGER PRIMARY KEY REFERENCES templates(id)
                            ON DELETE CASCADE, mean REAL NOT NULL, sd REAL NOT NULL,
                            members INTEGER NOT NULL);
INSERT INTO meta(key, value) VALUES ('application', 'mpuface-gallery'), ('schema_version', '4'),
    ('cohort_scale_mean', '0.25'), ('cohort_scale_sd', '0.0625'), ('cohort_matcher', 'adaptive'),
    ('next_template_id', '8'), ('next_subject_id', '3');
)sql";

Template small_template(const std::string& source) {
  Template t;
  TemplateGrid& g = t.grid;
  g.voxel_mm = 1.5f;
  g.band_mm = 4.5f;
  g.scale_mm = g.band_mm / MPU_CODE_MAX;
  g.bricks = {1, 1, 1};
  g.brick_index = {0};
  g.codes.assign(MPU_BRICK_VOXELS, 3);
  t.meta.source_name = source;
  return t;
}

Scan small_scan() {
  Scan s;
  s.points = {{0, 0, 0}, {10, 0, 0}, {0, 10, 0}};
  s.normals.assign(3, Eigen::Vector3f(0, 0, 1));
  return s;
}

// A gallery as version 1 wrote it: subject cara1 with one template and its scan.
std::filesystem::path write_version1_gallery(const std::filesystem::path& dir) {
  const std::filesystem::path file = dir / "v1.db";
  const sqlite::Database db(file, true);
  db.exec(kVersion1Schema);
  db.exec("INSERT INTO subjects(label, created) VALUES ('cara1', '2024-01-02T03:04:05Z')");
  const std::string blob = serialize_template(small_template("cara1_frontal1.wrl"));
  const std::string ply = format_scan(small_scan(), ScanFormat::kPly);
  db.prepare(
        "INSERT INTO templates(subject_id, blob, checksum, created, source_name) "
        "VALUES (1, ?1, ?2, '2024-01-02T03:04:05Z', 'cara1_frontal1.wrl')")
      .bind_blob(1, blob)
      .bind(2, std::int64_t{crc32(blob)})
      .run();
  db.prepare("INSERT INTO scans(template_id, ply, points, checksum) VALUES (1, ?1, 3, ?2)")
      .bind_blob(1, ply)
      .bind(2, std::int64_t{crc32(ply)})
      .run();
  return file;
}

std::string stored_version(const std::filesystem::path& file) {
  const sqlite::Database db(file, false);
  auto st = db.prepare("SELECT value FROM meta WHERE key = 'schema_version'");
  return st.step() ? st.text(0) : std::string();
}

AcquisitionQuality some_quality() {
  AcquisitionQuality q;
  q.landmark_method = "reference";
  q.landmark_confidence = 0.375;
  q.fallback_used = true;
  q.face_located = true;
  q.location_confidence = 0.8125;
  q.spacing_mm = 2.25;
  q.depth_step_mm = 4.0;
  q.noise_mm = 0.625;
  q.points = 123456;
  q.weak = true;
  return q;
}

void expect_same_quality(const AcquisitionQuality& a, const AcquisitionQuality& b) {
  EXPECT_EQ(a.landmark_method, b.landmark_method);
  EXPECT_EQ(a.landmark_confidence, b.landmark_confidence);
  EXPECT_EQ(a.fallback_used, b.fallback_used);
  EXPECT_EQ(a.face_located, b.face_located);
  EXPECT_EQ(a.location_confidence, b.location_confidence);
  EXPECT_EQ(a.spacing_mm, b.spacing_mm);
  EXPECT_EQ(a.depth_step_mm, b.depth_step_mm);
  EXPECT_EQ(a.noise_mm, b.noise_mm);
  EXPECT_EQ(a.points, b.points);
  EXPECT_EQ(a.weak, b.weak);
}

TEST(GalleryStoreSchema, ANewGalleryHasTheCurrentVersionAndKeepsQuality) {
  const std::filesystem::path file = temp_dir("") / "new.db";
  GalleryStore store = GalleryStore::open(file, true);
  EXPECT_EQ(stored_version(file), std::to_string(kGallerySchemaVersion));
  const std::int64_t with =
      store.enroll("cara1", small_template("a.wrl"), small_scan(), some_quality());
  const std::int64_t without = store.enroll("cara2", small_template("b.wrl"), small_scan());
  const auto rows = store.templates();
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].id, with);
  ASSERT_TRUE(rows[0].quality.has_value());
  expect_same_quality(*rows[0].quality, some_quality());
  EXPECT_EQ(rows[1].id, without);
  EXPECT_FALSE(rows[1].quality.has_value());
  const auto loaded = store.load_templates();
  ASSERT_EQ(loaded.size(), 2u);
  ASSERT_TRUE(loaded[0].row.quality.has_value());
  expect_same_quality(*loaded[0].row.quality, some_quality());
  EXPECT_TRUE(store.check().ok());
}

TEST(GalleryStoreSchema, AVersion1GalleryIsMigratedOnOpenAfterABackupCopy) {
  const std::filesystem::path file = write_version1_gallery(temp_dir(""));
  {
    const GalleryStore store = GalleryStore::open(file, false);
    ASSERT_TRUE(store.migration().has_value());
    EXPECT_EQ(store.migration()->from_version, 1);
    std::filesystem::path backup = file;
    backup += ".schema1.bak";
    EXPECT_EQ(store.migration()->backup, backup);
    EXPECT_EQ(stored_version(backup), "1");  // the file as it was
    EXPECT_EQ(stored_version(file), std::to_string(kGallerySchemaVersion));
    const auto rows = store.templates();
    ASSERT_EQ(rows.size(), 1u);
    EXPECT_EQ(rows[0].subject, "cara1");
    EXPECT_EQ(rows[0].source_name, "cara1_frontal1.wrl");
    EXPECT_FALSE(rows[0].quality.has_value());  // enrolled before: none
    const auto loaded = store.load_templates();
    ASSERT_EQ(loaded.size(), 1u);
    EXPECT_EQ(store.load_scan(1).points.size(), 3u);
    const CheckReport report = store.check();
    EXPECT_TRUE(report.ok()) << (report.problems.empty() ? "" : report.problems[0]);
  }
  GalleryStore store = GalleryStore::open(file, false);
  EXPECT_FALSE(store.migration().has_value());  // once
  const std::int64_t id =
      store.enroll("cara2", small_template("cara2_frontal1.wrl"), small_scan(), some_quality());
  EXPECT_EQ(id, 2);
  const auto rows = GalleryStore::open(file, false).templates();
  ASSERT_EQ(rows.size(), 2u);
  ASSERT_TRUE(rows[1].quality.has_value());
  expect_same_quality(*rows[1].quality, some_quality());
  EXPECT_TRUE(store.check().ok());
  EXPECT_EQ(store.enroll("cara3", small_template("c.wrl"), small_scan()), 3);
  // The backup is an mpuface gallery of its version, and opening it migrates it in turn, after
  // a copy of its own.
  std::filesystem::path backup = file;
  backup += ".schema1.bak";
  const GalleryStore old = GalleryStore::open(backup, false);
  EXPECT_EQ(old.templates().size(), 1u);
}

// A read-only gallery of an older schema is read as it is.
TEST(GalleryStoreSchema, AReadOnlyOlderGalleryIsReadAsItIs) {
  if (::geteuid() == 0) GTEST_SKIP() << "root writes read-only files: nothing to test";
  const std::filesystem::path dir = temp_dir("");
  const std::filesystem::path file = write_version1_gallery(dir);
  namespace fs = std::filesystem;
  fs::permissions(file, fs::perms::owner_read);
  fs::permissions(dir, fs::perms::owner_read | fs::perms::owner_exec);
  try {
    const GalleryStore store = GalleryStore::open(file, false);
    EXPECT_FALSE(store.migration().has_value());
    EXPECT_EQ(store.templates().size(), 1u);
  } catch (const Error& e) {
    ADD_FAILURE() << e.what();
  }
  fs::permissions(dir, fs::perms::owner_all);
  fs::permissions(file, fs::perms::owner_read | fs::perms::owner_write);
  EXPECT_EQ(stored_version(file), "1");
}

// A template enrolled before the source_hash column is found by the hash in its blob (the
// migration leaves its column NULL); one enrolled after, by the column.
TEST(GalleryStoreSchema, SourcesOfOlderTemplatesAreFoundInTheirBlobs) {
  const std::filesystem::path file = write_version1_gallery(temp_dir(""));
  const std::uint64_t old_hash = small_template("x").meta.source_hash;  // what the blob holds
  GalleryStore store = GalleryStore::open(file, false);  // migrated: its hash column is NULL
  EXPECT_EQ(store.find_source("cara1", old_hash), std::optional<std::int64_t>(1));
  EXPECT_FALSE(store.find_source("cara1", old_hash + 1).has_value());
  EXPECT_FALSE(store.find_source("nobody", old_hash).has_value());
  Template t = small_template("cara1_sonrisa.wrl");
  t.meta.source_hash = 0xfeedfacecafebeefULL;
  const std::int64_t id = store.enroll("cara1", t, small_scan());
  EXPECT_EQ(stored_version(file), std::to_string(kGallerySchemaVersion));
  EXPECT_EQ(store.find_source("cara1", old_hash), std::optional<std::int64_t>(1));
  EXPECT_EQ(store.find_source("cara1", 0xfeedfacecafebeefULL), std::optional<std::int64_t>(id));
  EXPECT_FALSE(store.find_source("cara2", 0xfeedfacecafebeefULL).has_value());
}

// A gallery file as schema 4 writes it (subject 2 with template 7, its statistics and a cohort
// member) opens without migration, and every part of it reads back.
TEST(GalleryStoreSchema, AVersion4GalleryOpensAsItIs) {
  const std::filesystem::path file = temp_dir("") / "v4.db";
  {
    const sqlite::Database db(file, true);
    db.exec(kVersion4Schema);
    db.exec("INSERT INTO subjects(id, label, created) VALUES (2, 'cara2', '2026-12-25T00:00:00Z')");
    const std::string blob = serialize_template(small_template("cara2_frontal1.ply"));
    const std::string ply = format_scan(small_scan(), ScanFormat::kPly);
    db.prepare(
          "INSERT INTO templates(id, subject_id, blob, checksum, created, source_name, "
          "landmark_method, weak, source_hash) VALUES (7, 2, ?1, ?2, '2026-12-25T00:00:00Z', "
          "'cara2_frontal1.ply', 'hk', 0, '00000000000000aa')")
        .bind_blob(1, blob)
        .bind(2, std::int64_t{crc32(blob)})
        .run();
    db.prepare("INSERT INTO scans(template_id, ply, points, checksum) VALUES (7, ?1, 3, ?2)")
        .bind_blob(1, ply)
        .bind(2, std::int64_t{crc32(ply)})
        .run();
    db.prepare("INSERT INTO cohort(subject_id, probe, checksum) VALUES (2, ?1, ?2)")
        .bind_blob(1, ply)
        .bind(2, std::int64_t{crc32(ply)})
        .run();
    db.exec("INSERT INTO template_norms VALUES (7, 0.3, 0.05, 40)");
  }
  GalleryStore store = GalleryStore::open(file, false);
  EXPECT_FALSE(store.migration().has_value());
  const auto rows = store.templates();
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].id, 7);
  EXPECT_EQ(rows[0].subject, "cara2");
  ASSERT_TRUE(rows[0].quality.has_value());
  EXPECT_EQ(rows[0].quality->landmark_method, "hk");
  EXPECT_EQ(store.find_source("cara2", 0xaa), std::optional<std::int64_t>(7));
  EXPECT_EQ(store.load_cohort().size(), 1u);
  const CohortInfo info = store.cohort_info();
  EXPECT_EQ(info.scale.mean, 0.25);
  EXPECT_EQ(info.matcher, "adaptive");
  ASSERT_EQ(store.template_norms().size(), 1u);
  EXPECT_EQ(store.template_norms()[0].second.members, 40u);
  EXPECT_TRUE(store.check().ok());
  // Its id counters hold: the next template is 8, the next subject 3.
  EXPECT_EQ(store.enroll("cara9", small_template("c.wrl"), small_scan()), 8);
  EXPECT_EQ(store.subjects().back().id, 3);
}

}  // namespace
}  // namespace mpuface
