// The score normalisation's cohort in the gallery (schema 4): members, statistics and scale
// round-trip; an unknown member rolls the whole change back; removing a subject removes its
// member probe and its templates' statistics (no biometric copy stays behind); load_gallery
// hands the statistics over in item order, with none for templates enrolled without them. And a
// removed subject's data is gone from the file's bytes (main file and WAL), not only unlinked;
// and ids of removed rows are never given again.
#include <fstream>
#include <iterator>

#include <gtest/gtest.h>

#include "bake/template.hpp"
#include "store/gallery_load.hpp"
#include "store/gallery_store.hpp"
#include "store/sqlite_db.hpp"
#include "store_test_util.hpp"
#include "test_util.hpp"

namespace mpuface {
namespace {

using testing::expect_error;
using testing::temp_dir;

using testing::one_brick;
using testing::patch;

std::int64_t count(const GalleryStore& store, const std::string& table) {
  const sqlite::Database db(store.path(), false);
  auto st = db.prepare("SELECT count(*) FROM " + table);
  return st.step() ? st.integer(0) : -1;
}

TEST(GalleryCohortStore, RoundTripsAndRemovesWithItsSubject) {
  const auto file = temp_dir("cohort_store") / "g.db";
  GalleryStore store = GalleryStore::open(file, true);
  const std::int64_t a = store.enroll("ana", one_brick(1), patch(1));
  const std::int64_t b = store.enroll("bo", one_brick(2), patch(2));
  const std::int64_t c = store.enroll("cy", one_brick(3), patch(3));
  EXPECT_EQ(store.cohort_info().members, 0u);
  EXPECT_TRUE(load_gallery(store, false).norms.empty());

  store.set_cohort({{"ana", patch(10)}, {"bo", patch(20)}},
                   {{a, {0.25, 0.0625, 1}}, {b, {0.5, 0.125, 1}}, {c, {0.375, 0.25, 2}}},
                   {0.375, 0.125}, "adaptive");
  const CohortInfo info = store.cohort_info();
  EXPECT_EQ(info.members, 2u);
  EXPECT_EQ(info.normalised_templates, 3u);
  EXPECT_EQ(info.scale.mean, 0.375);
  EXPECT_EQ(info.scale.sd, 0.125);
  EXPECT_EQ(info.matcher, "adaptive");
  const std::vector<CohortMember> members = store.load_cohort();
  ASSERT_EQ(members.size(), 2u);
  EXPECT_EQ(members[0].subject, "ana");
  EXPECT_EQ(members[1].probe.points, patch(20).points);

  // A later template enrolled with its statistics; load_gallery in template id order.
  const std::int64_t d =
      store.enroll("dee", one_brick(4), patch(4), std::nullopt, false, CohortStats{0.125, 0.5, 2});
  const std::int64_t e = store.enroll("eve", one_brick(5), patch(5));  // without statistics
  const LoadedGallery g = load_gallery(store, false);
  ASSERT_EQ(g.norms.size(), 5u);
  EXPECT_EQ(g.norms[1].mean, 0.5);
  EXPECT_EQ(g.norms[3].sd, 0.5);
  EXPECT_EQ(g.norms[3].members, 2u);
  EXPECT_EQ(g.norms[4].members, 0u);  // eve keeps her raw scores
  EXPECT_EQ(g.template_ids[3], d);
  EXPECT_EQ(g.template_ids[4], e);
  EXPECT_EQ(g.norm_scale.mean, 0.375);
  EXPECT_EQ(g.norm_matcher, "adaptive");

  // Removing a member removes its probe and its template's statistics.
  EXPECT_EQ(store.remove_subject("ana"), 1u);
  EXPECT_EQ(store.load_cohort().size(), 1u);
  EXPECT_EQ(count(store, "cohort"), 1);
  EXPECT_EQ(count(store, "template_norms"), 3);  // bo, cy, dee
  EXPECT_TRUE(store.check().ok());

  store.clear_cohort();
  EXPECT_EQ(store.cohort_info().members, 0u);
  EXPECT_FALSE(store.cohort_info().scale.valid());
  EXPECT_TRUE(load_gallery(store, false).norms.empty());
}

TEST(GalleryCohortStore, AnUnknownMemberChangesNothing) {
  const auto file = temp_dir("cohort_unknown") / "g.db";
  GalleryStore store = GalleryStore::open(file, true);
  const std::int64_t a = store.enroll("ana", one_brick(1), patch(1));
  store.set_cohort({{"ana", patch(10)}}, {{a, {0.25, 0.0625, 1}}}, {0.25, 0.0625}, "adaptive");
  expect_error(
      [&] {
        store.set_cohort({{"ana", patch(11)}, {"nobody", patch(12)}}, {}, {0.5, 0.5}, "kdtree");
      },
      ErrorKind::kUsage, "cohort member 'nobody' is not an enrolled subject");
  const CohortInfo info = store.cohort_info();  // the earlier cohort, untouched
  EXPECT_EQ(info.members, 1u);
  EXPECT_EQ(info.matcher, "adaptive");
  EXPECT_EQ(store.load_cohort().front().probe.points, patch(10).points);
}

TEST(GalleryCohortStore, ADamagedMemberIsReportedByName) {
  const auto file = temp_dir("cohort_damaged") / "g.db";
  GalleryStore store = GalleryStore::open(file, true);
  const std::int64_t a = store.enroll("ana", one_brick(1), patch(1));
  store.set_cohort({{"ana", patch(10)}}, {{a, {0.25, 0.0625, 1}}}, {0.25, 0.0625}, "adaptive");
  {
    const sqlite::Database db(file, false);
    db.exec("UPDATE cohort SET checksum = checksum + 1");
  }
  expect_error([&] { (void)store.load_cohort(); }, ErrorKind::kParse, "cohort probe of 'ana'");
}

std::string file_bytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

TEST(GalleryStoreErasure, ARemovedSubjectLeavesNoBytesInTheFile) {
  const auto file = temp_dir("erasure") / "g.db";
  const std::string marker = "ERASE-ME-7f3a91c2";
  GalleryStore store = GalleryStore::open(file, true);
  Template t = one_brick(7);
  t.meta.source_name = marker + ".ply";
  store.enroll("keep", one_brick(1), patch(1));
  store.enroll(marker, t, patch(2));
  const auto on_disk = [&] {
    std::filesystem::path wal = file;
    wal += "-wal";
    return file_bytes(file) + file_bytes(wal);
  };
  ASSERT_NE(on_disk().find(marker), std::string::npos);  // there while enrolled
  EXPECT_EQ(store.remove_subject(marker), 1u);
  EXPECT_EQ(on_disk().find(marker), std::string::npos);
  EXPECT_EQ(store.subjects().size(), 1u);
  EXPECT_TRUE(store.check().ok());
}

// Template and subject ids are never given twice: a removed subject's ids stay retired, and a
// label enrolled again gets new ones.
TEST(GalleryStoreIds, IdsOfRemovedRowsAreNeverGivenAgain) {
  GalleryStore store = GalleryStore::open(temp_dir("ids") / "g.db", true);
  const std::int64_t a = store.enroll("ana", one_brick(1), patch(1));
  const std::int64_t b = store.enroll("bo", one_brick(2), patch(2));
  const std::int64_t bo_subject = store.subjects().back().id;
  EXPECT_EQ(store.remove_subject("bo"), 1u);
  const std::int64_t c = store.enroll("cy", one_brick(3), patch(3));
  EXPECT_GT(c, b);
  EXPECT_GT(store.subjects().back().id, bo_subject);
  EXPECT_EQ(store.remove_subject("cy"), 1u);
  const std::int64_t again = store.enroll("bo", one_brick(4), patch(4));  // the label returns
  EXPECT_GT(again, c);
  EXPECT_GT(store.subjects().back().id, bo_subject + 1);
  EXPECT_LT(a, b);
  // Replacing a subject's templates retires their ids too.
  const std::int64_t replaced = store.enroll("ana", one_brick(5), patch(5), std::nullopt, true);
  EXPECT_GT(replaced, again);
  EXPECT_EQ(store.templates().size(), 2u);
}

}  // namespace
}  // namespace mpuface
