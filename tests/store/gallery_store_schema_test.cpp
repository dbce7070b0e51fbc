// The gallery's schema versions (store/gallery_schema.hpp): a gallery written by the first
// version (no quality columns) opens, lists, loads and checks with no quality and is left at its
// version; its first enrollment migrates it, and the quality of new templates round-trips.
#include <string>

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

Template small_template(const std::string& source) {
  Template t;
  TemplateGrid& g = t.grid;
  g.voxel_mm = 1.5f;
  g.band_mm = 4.5f;
  g.scale_mm = g.band_mm / MPU_CODE_MAX;
  g.bricks = {1, 1, 1};
  g.brick_index = {0};
  g.codes.assign(MPU_BRICK_VOXELS, 3);
  g.valid.assign(MPU_BRICK_MASK_BYTES, 0xff);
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

TEST(GalleryStoreSchema, AVersion1GalleryIsReadAsItIsAndMigratedByItsFirstEnrollment) {
  const std::filesystem::path file = write_version1_gallery(temp_dir(""));
  {
    const GalleryStore store = GalleryStore::open(file, false);
    const auto rows = store.templates();
    ASSERT_EQ(rows.size(), 1u);
    EXPECT_EQ(rows[0].subject, "cara1");
    EXPECT_EQ(rows[0].source_name, "cara1_frontal1.wrl");
    EXPECT_FALSE(rows[0].quality.has_value());
    const auto loaded = store.load_templates();
    ASSERT_EQ(loaded.size(), 1u);
    EXPECT_FALSE(loaded[0].row.quality.has_value());
    EXPECT_EQ(store.load_scan(1).points.size(), 3u);
    const CheckReport report = store.check();
    EXPECT_TRUE(report.ok()) << (report.problems.empty() ? "" : report.problems[0]);
  }
  EXPECT_EQ(stored_version(file), "1");  // reading left it as it was

  GalleryStore store = GalleryStore::open(file, false);
  const std::int64_t id =
      store.enroll("cara2", small_template("cara2_frontal1.wrl"), small_scan(), some_quality());
  EXPECT_EQ(id, 2);
  EXPECT_EQ(stored_version(file), std::to_string(kGallerySchemaVersion));
  const auto rows = GalleryStore::open(file, false).templates();
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_FALSE(rows[0].quality.has_value());  // enrolled before: none
  ASSERT_TRUE(rows[1].quality.has_value());
  expect_same_quality(*rows[1].quality, some_quality());
  EXPECT_TRUE(store.check().ok());
  // A second enrollment finds the columns there (the migration runs once).
  EXPECT_EQ(store.enroll("cara3", small_template("c.wrl"), small_scan()), 3);
}

// A template enrolled before the source_hash column is found by the hash in its blob, before
// and after the migration; one enrolled after, by the column.
TEST(GalleryStoreSchema, SourcesOfOlderTemplatesAreFoundInTheirBlobs) {
  const std::filesystem::path file = write_version1_gallery(temp_dir(""));
  const std::uint64_t old_hash = small_template("x").meta.source_hash;  // what the blob holds
  {
    const GalleryStore store = GalleryStore::open(file, false);
    EXPECT_EQ(store.find_source("cara1", old_hash), std::optional<std::int64_t>(1));
    EXPECT_FALSE(store.find_source("cara1", old_hash + 1).has_value());
    EXPECT_FALSE(store.find_source("nobody", old_hash).has_value());
  }
  EXPECT_EQ(stored_version(file), "1");  // looking it up wrote nothing
  GalleryStore store = GalleryStore::open(file, false);
  Template t = small_template("cara1_sonrisa.wrl");
  t.meta.source_hash = 0xfeedfacecafebeefULL;
  const std::int64_t id = store.enroll("cara1", t, small_scan());
  EXPECT_EQ(stored_version(file), std::to_string(kGallerySchemaVersion));
  EXPECT_EQ(store.find_source("cara1", old_hash), std::optional<std::int64_t>(1));
  EXPECT_EQ(store.find_source("cara1", 0xfeedfacecafebeefULL), std::optional<std::int64_t>(id));
  EXPECT_FALSE(store.find_source("cara2", 0xfeedfacecafebeefULL).has_value());
}

}  // namespace
}  // namespace mpuface
