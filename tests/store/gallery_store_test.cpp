// The SQLite gallery store: create, enroll, read back, remove, check, refusal of foreign files,
// atomic enrollment and concurrent connections.
#include <atomic>
#include <cmath>
#include <fstream>
#include <regex>
#include <thread>

#include "bake/template.hpp"
#include "mpuface/scan_io.hpp"
#include "store/gallery_store.hpp"
#include "store/sqlite_db.hpp"
#include "template_v1.hpp"
#include "test_util.hpp"

namespace mpuface {
namespace {

using testing::expect_error;
using testing::temp_dir;

Template make_template(int seed, const std::string& source) {
  Template t;
  TemplateGrid& g = t.grid;
  g.voxel_mm = 1.5f;
  g.band_mm = 4.5f;
  g.scale_mm = g.band_mm / MPU_CODE_MAX;
  g.origin = Eigen::Vector3f(-60.0f + seed, -80.5f, -20.25f);
  g.bricks = {2, 2, 1};
  g.brick_index = {0, MPU_EMPTY_BRICK, 1, MPU_EMPTY_BRICK};
  g.codes.resize(2 * MPU_BRICK_VOXELS);
  for (std::size_t i = 0; i < g.codes.size(); ++i) g.codes[i] = std::int8_t(i * 7 % 255 - 127);
  t.meta.landmarks["nose_tip"] = {Eigen::Vector3f(0.5f, 1.25f, 30.0f + seed), 0.9f};
  t.meta.landmarks["eye_inner_left"] = {Eigen::Vector3f(-15.0f, 32.0f, 5.0f), 0.0f};
  t.meta.canonical(0, 3) = 12.5f;
  t.meta.canonical(1, 2) = 0.25f;
  t.meta.mpu.epsilon_mm = 0.3;
  t.meta.mpu.max_level = 7;
  t.meta.source_hash = 0x0123456789abcdefULL + static_cast<std::uint64_t>(seed);
  t.meta.source_name = source;
  return t;
}

Scan make_scan(float shift) {
  Scan s;
  s.points = {{0, 0, shift}, {10, 0, shift}, {0, 10, shift}, {10, 10, shift + 1}};
  s.normals.assign(4, Eigen::Vector3f(0, 0, 1));
  s.triangles = {{0, 1, 2}, {1, 3, 2}};
  s.colors = {{1, 2, 3}, {4, 5, 6}, {7, 8, 9}, {250, 251, 252}};
  return s;
}

void expect_same(const Template& a, const Template& b) {
  EXPECT_EQ(a.grid.voxel_mm, b.grid.voxel_mm);
  EXPECT_EQ(a.grid.band_mm, b.grid.band_mm);
  EXPECT_EQ(a.grid.scale_mm, b.grid.scale_mm);
  EXPECT_EQ(a.grid.origin, b.grid.origin);
  EXPECT_EQ(a.grid.bricks, b.grid.bricks);
  EXPECT_EQ(a.grid.brick_index, b.grid.brick_index);
  EXPECT_EQ(a.grid.codes, b.grid.codes);
  ASSERT_EQ(a.meta.landmarks.size(), b.meta.landmarks.size());
  for (const auto& [name, lm] : a.meta.landmarks) {
    ASSERT_TRUE(b.meta.landmarks.count(name)) << name;
    EXPECT_EQ(lm.position, b.meta.landmarks.at(name).position) << name;
    EXPECT_EQ(lm.confidence, b.meta.landmarks.at(name).confidence) << name;
  }
  EXPECT_EQ(a.meta.canonical, b.meta.canonical);
  EXPECT_EQ(a.meta.mpu.epsilon_mm, b.meta.mpu.epsilon_mm);
  EXPECT_EQ(a.meta.mpu.max_level, b.meta.mpu.max_level);
  EXPECT_EQ(a.meta.source_hash, b.meta.source_hash);
  EXPECT_EQ(a.meta.source_name, b.meta.source_name);
}

std::int64_t count(const std::filesystem::path& db, const std::string& table) {
  sqlite::Database raw(db, false);
  auto st = raw.prepare("SELECT count(*) FROM " + table);
  return st.step() ? st.integer(0) : -1;
}

// A gallery with cara1 (templates 1 and 2) and cara2 (template 3).
struct Fixture {
  std::filesystem::path file;
  std::vector<Template> templates{make_template(1, "cara1_frontal1.wrl"),
                                  make_template(2, "cara1_sonrisa.wrl"),
                                  make_template(3, "cara2_frontal1.wrl")};
  std::vector<Scan> scans{make_scan(1), make_scan(2), make_scan(3)};
  std::vector<std::int64_t> ids;

  explicit Fixture(const std::filesystem::path& dir) : file(dir / "gallery.db") {
    GalleryStore store = GalleryStore::open(file, true);
    const char* subjects[] = {"cara1", "cara1", "cara2"};
    for (int i = 0; i < 3; ++i) ids.push_back(store.enroll(subjects[i], templates[i], scans[i]));
  }
};

TEST(GalleryStore, CreateEnrollReopenReadsBackEqual) {
  Fixture f(temp_dir(""));
  EXPECT_EQ(f.ids, (std::vector<std::int64_t>{1, 2, 3}));
  const GalleryStore store = GalleryStore::open(f.file, false);
  EXPECT_EQ(store.path(), f.file);

  const auto subjects = store.subjects();
  ASSERT_EQ(subjects.size(), 2u);
  EXPECT_EQ(subjects[0].label, "cara1");
  EXPECT_EQ(subjects[0].templates, 2u);
  EXPECT_EQ(subjects[1].label, "cara2");
  EXPECT_EQ(subjects[1].templates, 1u);
  const std::regex iso(R"(\d{4}-\d\d-\d\dT\d\d:\d\d:\d\dZ)");
  EXPECT_TRUE(std::regex_match(subjects[0].created, iso)) << subjects[0].created;

  const auto rows = store.templates();
  ASSERT_EQ(rows.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    const std::string blob = serialize_template(f.templates[i]);
    EXPECT_EQ(rows[i].id, f.ids[i]);
    EXPECT_EQ(rows[i].subject, i < 2 ? "cara1" : "cara2");
    EXPECT_EQ(rows[i].subject_id, subjects[i < 2 ? 0 : 1].id);
    EXPECT_EQ(rows[i].source_name, f.templates[i].meta.source_name);
    EXPECT_EQ(rows[i].checksum, crc32(blob));
    EXPECT_EQ(rows[i].bytes, blob.size());
    EXPECT_TRUE(std::regex_match(rows[i].created, iso)) << rows[i].created;
  }

  const auto loaded = store.load_templates();
  ASSERT_EQ(loaded.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(loaded[i].row.id, f.ids[i]);
    expect_same(loaded[i].tmpl, f.templates[i]);
    // Points, normals, colours and triangles all round-trip exactly through binary PLY.
    EXPECT_EQ(format_scan(store.load_scan(f.ids[i]), ScanFormat::kPly),
              format_scan(f.scans[i], ScanFormat::kPly));
  }
  expect_error([&] { (void)store.load_scan(99); }, ErrorKind::kUsage, "template 99");

  sqlite::Database raw(f.file, false);
  auto mode = raw.prepare("PRAGMA journal_mode");
  ASSERT_TRUE(mode.step());
  EXPECT_EQ(mode.text(0), "wal");
}

TEST(GalleryStore, RemoveSubjectCascades) {
  Fixture f(temp_dir(""));
  {
    GalleryStore store = GalleryStore::open(f.file, false);
    EXPECT_EQ(store.remove_subject("nobody"), 0u);
    EXPECT_EQ(store.remove_subject("cara1"), 2u);
    ASSERT_EQ(store.subjects().size(), 1u);
    EXPECT_EQ(store.subjects()[0].label, "cara2");
    ASSERT_EQ(store.templates().size(), 1u);
    EXPECT_EQ(store.templates()[0].id, f.ids[2]);
    expect_error([&] { (void)store.load_scan(f.ids[0]); }, ErrorKind::kUsage, "template 1");
    EXPECT_TRUE(store.check().ok());
  }
  EXPECT_EQ(count(f.file, "scans"), 1);
  EXPECT_EQ(count(f.file, "templates"), 1);
}

// enroll(..., replace_subject) swaps a subject's templates in one transaction; other subjects
// keep theirs; find_source follows.
TEST(GalleryStore, ReplaceSubjectSwapsItsTemplatesInOneTransaction) {
  Fixture f(temp_dir(""));
  GalleryStore store = GalleryStore::open(f.file, false);
  const Template& first = f.templates[0];  // cara1's first
  EXPECT_EQ(store.find_source("cara1", first.meta.source_hash),
            std::optional<std::int64_t>(f.ids[0]));
  const Template fresh = make_template(7, "cara1_again.wrl");
  const std::int64_t id = store.enroll("cara1", fresh, make_scan(7), std::nullopt, true);
  const auto rows = store.templates();
  ASSERT_EQ(rows.size(), 2u);  // cara1's new one and cara2's
  EXPECT_EQ(rows[0].id, f.ids[2]);
  EXPECT_EQ(rows[1].id, id);
  EXPECT_FALSE(store.find_source("cara1", first.meta.source_hash).has_value());
  EXPECT_EQ(store.find_source("cara1", fresh.meta.source_hash), std::optional<std::int64_t>(id));
  EXPECT_EQ(count(f.file, "scans"), 2);
  EXPECT_TRUE(store.check().ok());
}

// A backup taken while another connection holds an open write transaction (the overlap is
// forced, not left to timing) has the committed state only; restoring it undoes later work.
TEST(GalleryStore, BackupDuringAWriteAndRestore) {
  const std::filesystem::path dir = temp_dir("");
  Fixture f(dir);
  GalleryStore store = GalleryStore::open(f.file, false);
  const std::filesystem::path copy = dir / "backup.db";
  {
    sqlite::Database writer(f.file, false);
    sqlite::Transaction tx(writer);
    writer.exec("INSERT INTO subjects(label, created) VALUES ('uncommitted', 'now')");
    store.backup(copy);  // WAL: the writer does not block the backup's read snapshot
    tx.commit();
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "backup.db.partial"));
  {
    const GalleryStore b = GalleryStore::open(copy, false);
    EXPECT_EQ(b.templates().size(), 3u);
    EXPECT_EQ(b.subjects().size(), 2u);  // not the uncommitted one
    EXPECT_TRUE(b.check().ok());
  }
  expect_error([&] { store.backup(copy); }, ErrorKind::kUsage, "exists");

  store.enroll("cara3", make_template(9, "cara3.wrl"), make_scan(9));
  ASSERT_EQ(store.templates().size(), 4u);
  store.restore_from(copy);
  EXPECT_EQ(store.templates().size(), 3u);
  EXPECT_EQ(store.subjects().size(), 2u);
  EXPECT_TRUE(store.check().ok());
  // A new connection sees the restored contents too.
  EXPECT_EQ(GalleryStore::open(f.file, false).templates().size(), 3u);

  // A file that is not a gallery is refused and leaves the gallery as it was.
  const std::filesystem::path junk = dir / "junk.db";
  { std::ofstream(junk) << "not a database"; }
  expect_error([&] { store.restore_from(junk); }, ErrorKind::kUsage, "junk.db");
  EXPECT_EQ(store.templates().size(), 3u);
}

TEST(GalleryStore, CheckFindsCorruptBlobs) {
  Fixture f(temp_dir(""));
  const GalleryStore store = GalleryStore::open(f.file, false);
  CheckReport report = store.check();
  EXPECT_TRUE(report.ok()) << report.problems.front();
  EXPECT_EQ(report.templates, 3u);
  EXPECT_EQ(report.scans, 3u);

  {  // flip one payload byte of template 2 and break the stored checksum of scan 3
    sqlite::Database raw(f.file, false);
    auto read = raw.prepare("SELECT blob FROM templates WHERE id = 2");
    ASSERT_TRUE(read.step());
    std::string blob(read.blob(0));
    blob[blob.size() / 2] = static_cast<char>(blob[blob.size() / 2] ^ 0x40);
    raw.prepare("UPDATE templates SET blob = ?1 WHERE id = 2").bind_blob(1, blob).run();
    raw.exec("UPDATE scans SET checksum = checksum + 1 WHERE template_id = 3");
  }
  report = store.check();
  ASSERT_FALSE(report.ok());
  std::string all;
  for (const auto& p : report.problems) all += p + "\n";
  EXPECT_NE(all.find("template 2 (cara1): checksum mismatch"), std::string::npos) << all;
  EXPECT_NE(all.find("scan of template 3 (cara2): checksum mismatch"), std::string::npos) << all;
  EXPECT_EQ(all.find("template 1 "), std::string::npos) << all;
  expect_error([&] { (void)store.load_templates(); }, ErrorKind::kParse, "template 2");
}

// A gallery written by an older build holds templates of format version 1: they load as they
// were (converted exactly), older_templates() counts them, and upgrade_templates() rewrites them
// in the current format, the checksums with them.
TEST(GalleryStore, OlderTemplatesLoadAndUpgrade) {
  Fixture f(temp_dir(""));
  {
    sqlite::Database raw(f.file, false);
    for (const std::int64_t id : {f.ids[0], f.ids[2]}) {
      const std::size_t i = id == f.ids[0] ? 0 : 2;
      const std::string v1 = testing::serialize_template_v1(f.templates[i]);
      raw.prepare("UPDATE templates SET blob = ?1, checksum = ?2 WHERE id = ?3")
          .bind_blob(1, v1)
          .bind(2, std::int64_t{crc32(v1)})
          .bind(3, id)
          .run();
    }
  }
  GalleryStore store = GalleryStore::open(f.file, false);
  EXPECT_EQ(store.older_templates(), 2u);
  EXPECT_TRUE(store.check().ok());
  auto loaded = store.load_templates();
  ASSERT_EQ(loaded.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    SCOPED_TRACE(i);
    EXPECT_EQ(loaded[i].tmpl.meta.source_name, f.templates[i].meta.source_name);
    EXPECT_EQ(loaded[i].tmpl.grid.voxel_mm, f.templates[i].grid.voxel_mm);
  }
  EXPECT_EQ(store.upgrade_templates(), 2u);
  EXPECT_EQ(store.older_templates(), 0u);
  EXPECT_EQ(store.upgrade_templates(), 0u);
  EXPECT_TRUE(store.check().ok());
  const auto after = store.load_templates();
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(after[i].tmpl.grid.codes, loaded[i].tmpl.grid.codes) << i;
    EXPECT_EQ(after[i].tmpl.grid.brick_index, loaded[i].tmpl.grid.brick_index) << i;
  }
  {  // a corrupt older template stops the upgrade before anything is written
    sqlite::Database raw(f.file, false);
    const std::string v1 = testing::serialize_template_v1(f.templates[1]);
    raw.prepare("UPDATE templates SET blob = ?1, checksum = ?2 WHERE id = ?3")
        .bind_blob(1, v1)
        .bind(2, std::int64_t{crc32(v1) ^ 1u})
        .bind(3, f.ids[1])
        .run();
  }
  expect_error([&] { store.upgrade_templates(); }, ErrorKind::kParse, "checksum mismatch");
  EXPECT_EQ(store.older_templates(), 1u);
  {  // a blob of a newer version is not "older": the upgrade leaves it to the checks
    sqlite::Database raw(f.file, false);
    std::string newer = serialize_template(f.templates[1]);
    newer[4] = 3;
    raw.prepare("UPDATE templates SET blob = ?1, checksum = ?2 WHERE id = ?3")
        .bind_blob(1, newer)
        .bind(2, std::int64_t{crc32(newer)})
        .bind(3, f.ids[1])
        .run();
  }
  EXPECT_EQ(store.older_templates(), 0u);
  EXPECT_EQ(store.upgrade_templates(), 0u);
  EXPECT_FALSE(store.check().ok());
}

TEST(GalleryStore, RefusesMissingFilesAndFilesThatAreNotGalleries) {
  const auto dir = temp_dir("");
  expect_error([&] { (void)GalleryStore::open(dir / "none.db", false); }, ErrorKind::kIo,
               "none.db: no such gallery");
  EXPECT_FALSE(std::filesystem::exists(dir / "none.db"));
  const auto junk = dir / "junk.db";
  std::string bytes(4096, '\0');
  for (std::size_t i = 0; i < bytes.size(); ++i) bytes[i] = static_cast<char>(i * 2654435761u >> 7);
  testing::write_file(junk, bytes);
  const auto other = dir / "other.db";
  sqlite::Database(other, true).exec("CREATE TABLE notes(x TEXT); INSERT INTO notes VALUES('a')");
  for (const auto& file : {junk, other}) {
    for (const bool create : {false, true}) {
      expect_error([&] { (void)GalleryStore::open(file, create); }, ErrorKind::kUsage,
                   file.filename().string() + " is not an mpuface gallery");
    }
  }
  EXPECT_EQ(std::filesystem::file_size(junk), bytes.size());  // neither file was changed
  EXPECT_EQ(count(other, "notes"), 1);

  const auto meta = dir / "meta.db";
  sqlite::Database(meta, true)
      .exec(
          "CREATE TABLE meta(key TEXT PRIMARY KEY, value TEXT);"
          "INSERT INTO meta VALUES ('application', 'something-else'), ('schema_version', '1')");
  expect_error([&] { (void)GalleryStore::open(meta, true); }, ErrorKind::kUsage,
               "is not an mpuface gallery");

  const auto empty = dir / "empty.db";
  testing::write_file(empty, "");
  expect_error([&] { (void)GalleryStore::open(empty, false); }, ErrorKind::kUsage,
               "is not an mpuface gallery");
  EXPECT_TRUE(GalleryStore::open(empty, true).subjects().empty());  // create fills an empty file
}

TEST(GalleryStore, RefusesNewerSchema) {
  Fixture f(temp_dir(""));
  sqlite::Database(f.file, false).exec("UPDATE meta SET value = '7' WHERE key = 'schema_version'");
  expect_error(
      [&] { (void)GalleryStore::open(f.file, false); }, ErrorKind::kUsage,
      "was written by a newer mpuface (schema 7 > " + std::to_string(kGallerySchemaVersion) + ")");
}

TEST(GalleryStore, FailedEnrollWritesNothing) {
  Fixture f(temp_dir(""));
  GalleryStore store = GalleryStore::open(f.file, false);
  expect_error([&] { (void)store.enroll("", f.templates[0], f.scans[0]); }, ErrorKind::kUsage,
               "label is empty");
  Scan bad = f.scans[0];
  bad.points[1].x() = std::nanf("");
  expect_error([&] { (void)store.enroll("cara9", f.templates[0], bad); }, ErrorKind::kParse,
               "registered scan of 'cara9'");

  // A failure inside the transaction, after the subject and template rows were inserted.
  sqlite::Database(f.file, false)
      .exec(
          "CREATE TRIGGER fail BEFORE INSERT ON scans BEGIN SELECT RAISE(ABORT, 'injected'); END");
  expect_error([&] { (void)store.enroll("cara9", f.templates[0], f.scans[0]); }, ErrorKind::kIo,
               "injected");
  EXPECT_EQ(store.subjects().size(), 2u);
  EXPECT_EQ(store.templates().size(), 3u);
  EXPECT_EQ(count(f.file, "scans"), 3);

  sqlite::Database(f.file, false).exec("DROP TRIGGER fail");
  EXPECT_EQ(store.enroll("cara9", f.templates[0], f.scans[0]), 4);  // the connection still works
  EXPECT_EQ(store.subjects().size(), 3u);
  EXPECT_TRUE(store.check().ok());
}

TEST(GalleryStore, ReaderSeesCommittedStateWhileAnotherConnectionWrites) {
  Fixture f(temp_dir(""));
  const GalleryStore reader = GalleryStore::open(f.file, false);
  sqlite::Database writer(f.file, false);
  {
    sqlite::Transaction tx(writer);  // holds the write lock
    writer.exec("INSERT INTO subjects(label, created) VALUES ('pending', '2000-01-01T00:00:00Z')");
    EXPECT_EQ(reader.subjects().size(), 2u);  // not blocked, and sees no uncommitted row
    EXPECT_EQ(reader.load_templates().size(), 3u);
    tx.commit();
  }
  EXPECT_EQ(reader.subjects().size(), 3u);
}

TEST(GalleryStore, ConcurrentEnrollAndLoad) {
  Fixture f(temp_dir(""));
  constexpr int kWrites = 20;
  std::atomic<bool> done{false};
  std::atomic<int> reads{0}, bad_reads{0};
  std::thread reader_thread([&] {
    const GalleryStore reader = GalleryStore::open(f.file, false);
    std::size_t last = 0;
    while (!done.load()) {
      try {
        const auto loaded = reader.load_templates();
        if (loaded.size() < last || reader.templates().size() < loaded.size()) ++bad_reads;
        last = loaded.size();
        ++reads;
      } catch (const Error&) {
        ++bad_reads;
      }
    }
  });
  while (reads.load() + bad_reads.load() == 0) std::this_thread::yield();  // reader is running
  {
    GalleryStore writer = GalleryStore::open(f.file, false);
    GalleryStore second = GalleryStore::open(f.file, false);  // a second writer connection
    for (int i = 0; i < kWrites; ++i) {
      GalleryStore& s = i % 2 ? writer : second;
      s.enroll("subject" + std::to_string(i % 5), make_template(i, "s.wrl"), make_scan(i));
    }
  }
  done = true;
  reader_thread.join();
  EXPECT_GT(reads.load(), 0);
  EXPECT_EQ(bad_reads.load(), 0);
  const GalleryStore store = GalleryStore::open(f.file, false);
  EXPECT_EQ(store.templates().size(), 3u + kWrites);
  EXPECT_EQ(store.subjects().size(), 2u + 5u);
  EXPECT_TRUE(store.check().ok());
}

}  // namespace
}  // namespace mpuface
