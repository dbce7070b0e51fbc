// gallery_shard.hpp: every subject in exactly one shard (its part a stable hash), template ids,
// blobs, statistics, the cohort's scale and the calibration kept; new enrollments into
// different shards take different ids; a merge of every part gives the gallery back, and a merge
// of an incomplete, repeated or foreign set is refused.
#include <gtest/gtest.h>

#include <map>
#include <set>

#include "bake/template.hpp"
#include "identify/wire.hpp"
#include "store/gallery_load.hpp"
#include "store/gallery_shard.hpp"
#include "store/gallery_store.hpp"
#include "store_test_util.hpp"
#include "test_util.hpp"

namespace mpuface {
namespace {
namespace shard_test {  // unity builds share the other store tests' helper names

using testing::expect_error;
using testing::temp_dir;

using testing::one_brick;
using testing::patch;

// id -> (subject, checksum, statistics mean)
using Rows = std::map<std::int64_t, std::tuple<std::string, std::uint32_t, double>>;
Rows rows(const GalleryStore& g) {
  std::map<std::int64_t, double> norm;
  for (const auto& [id, s] : g.template_norms()) norm[id] = s.mean;
  Rows out;
  for (const TemplateRow& t : g.templates()) out[t.id] = {t.subject, t.checksum, norm[t.id]};
  return out;
}

TEST(GalleryShard, SplitsBySubjectKeepsEverythingAndMergesBack) {
  const auto dir = temp_dir("gallery_shard");
  const auto file = dir / "g.db";
  std::filesystem::remove_all(dir / "parts");
  {
    GalleryStore g = GalleryStore::open(file, true);
    std::vector<std::pair<std::int64_t, CohortStats>> norms;
    for (int s = 0; s < 12; ++s) {
      for (int t = 0; t < (s % 3 == 0 ? 2 : 1); ++t) {
        const std::int64_t id = g.enroll("s" + std::to_string(s), one_brick(10 * s + t), patch(s));
        norms.push_back({id, {0.01 * static_cast<double>(id), 0.1, 3}});
      }
    }
    g.set_cohort({{"s1", patch(50)}, {"s2", patch(60)}}, norms, {0.4, 0.1}, "adaptive");
    GalleryCalibration c;
    c.verify_threshold = 0.7;
    c.identify_threshold = 0.9;
    c.templates = 16;
    c.matcher = "adaptive";
    g.set_calibration(c);
  }
  const GalleryStore whole = GalleryStore::open(file, false);
  const Rows all = rows(whole);
  const std::vector<ShardSummary> shards = shard_gallery(file, 3, dir / "parts");
  ASSERT_EQ(shards.size(), 3u);
  Rows seen;
  std::set<std::int64_t> next_ids;
  for (const ShardSummary& s : shards) {
    EXPECT_EQ(s.path, shard_path(dir / "parts", "g", s.part, 3));
    GalleryStore g = GalleryStore::open(s.path, false);
    ASSERT_TRUE(g.shard_tag().has_value());
    EXPECT_EQ(g.shard_tag()->part, s.part);
    EXPECT_EQ(g.shard_tag()->parts, 3u);
    EXPECT_TRUE(g.check().ok());
    EXPECT_EQ(g.cohort_info().scale.mean, 0.4);  // the scale, the calibration: the whole's
    ASSERT_TRUE(g.calibration().has_value());
    EXPECT_EQ(g.calibration()->identify_threshold, 0.9);
    for (const auto& [id, row] : rows(g)) {
      EXPECT_EQ(shard_of(std::get<0>(row), 3), s.part) << std::get<0>(row);
      EXPECT_TRUE(seen.emplace(id, row).second) << "template " << id << " in two shards";
    }
    EXPECT_EQ(load_gallery(g, false).norms.size(), s.templates);  // statistics kept
    // A new enrollment takes an id of the shard's own block.
    const std::int64_t fresh = g.enroll("new" + std::to_string(s.part), one_brick(99), patch(9));
    EXPECT_GT(fresh, all.rbegin()->first);
    EXPECT_TRUE(next_ids.insert(fresh).second);
  }
  EXPECT_EQ(seen, all);  // every template once, unchanged

  // The same split twice refuses to overwrite; a shard is not split again.
  expect_error([&] { shard_gallery(file, 3, dir / "parts"); }, ErrorKind::kUsage, "exists");
  expect_error([&] { shard_gallery(shards[0].path, 2, dir / "again"); }, ErrorKind::kUsage,
               "merge the shards first");

  // Merge: all parts, once each.
  std::vector<std::filesystem::path> paths;
  for (const ShardSummary& s : shards) paths.push_back(s.path);
  expect_error(
      [&] {
        merge_shards({paths[0], paths[1]}, dir / "m1.db");
      },
      ErrorKind::kUsage, "2 of 3 shards");
  expect_error(
      [&] {
        merge_shards({paths[0], paths[0], paths[1]}, dir / "m2.db");
      },
      ErrorKind::kUsage, "does not fit");
  expect_error([&] { merge_shards({file}, dir / "m3.db"); }, ErrorKind::kUsage, "not a shard");
  std::filesystem::remove(dir / "merged.db");
  const ShardSummary m = merge_shards(paths, dir / "merged.db");
  EXPECT_EQ(m.templates, all.size() + 3);  // and the three new enrollments
  const GalleryStore merged = GalleryStore::open(dir / "merged.db", false);
  EXPECT_FALSE(merged.shard_tag().has_value());
  EXPECT_TRUE(merged.check().ok());
  Rows back = rows(merged);
  for (const auto& [id, row] : all) {
    ASSERT_TRUE(back.count(id)) << id;
    EXPECT_EQ(back[id], row);
  }
  EXPECT_EQ(merged.cohort_info().scale.mean, 0.4);
  EXPECT_EQ(merged.cohort_info().members, 2u);  // each member came back with its shard
  expect_error([&] { merge_shards(paths, dir / "merged.db"); }, ErrorKind::kUsage, "exists");
}

TEST(GalleryShard, AStableHashOfTheLabel) {
  EXPECT_EQ(shard_of("cara7", 4), shard_of("cara7", 4));
  std::set<std::size_t> used;
  for (int s = 0; s < 64; ++s) used.insert(shard_of("subject" + std::to_string(s), 4));
  EXPECT_EQ(used.size(), 4u);
  expect_error([] { shard_of("x", 0); }, ErrorKind::kUsage, "zero parts");
}

TEST(ShardWire, ATruncatedMessageIsAnErrorNotZeros) {
  wire::Writer w;
  w.put<std::uint64_t>(7);
  w.put_string("cara1");
  w.put_vector(std::vector<double>{1.5, 2.5});
  const std::string bytes = w.take();
  wire::Reader r(bytes);
  EXPECT_EQ(r.get<std::uint64_t>(), 7u);
  EXPECT_EQ(r.get_string(), "cara1");
  EXPECT_EQ(r.get_vector<double>(), (std::vector<double>{1.5, 2.5}));
  EXPECT_TRUE(r.done());
  for (std::size_t cut = 0; cut < bytes.size(); ++cut) {
    wire::Reader t(std::string_view(bytes).substr(0, cut));
    expect_error(
        [&] {
          t.get<std::uint64_t>();
          t.get_string();
          t.get_vector<double>();
        },
        ErrorKind::kInternal, "ends early");
  }
}

}  // namespace shard_test
}  // namespace
}  // namespace mpuface
