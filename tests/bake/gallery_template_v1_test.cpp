// Templates stored by builds before format version 2 (8^3 bricks, a dense index, a validity bit
// mask): read and converted exactly, so that a gallery of them keeps every sample; malformed
// ones give parse errors, never a crash.
#include <gtest/gtest.h>

#include "bake/bake.hpp"
#include "gallery_bake_shapes.hpp"
#include "template_v1.hpp"
#include "test_util.hpp"

namespace mpuface {
namespace {

using testing::serialize_template_v1;
using testing::Sphere;
using testing::sphere_samples;

Template sphere_template(bool prune) {
  BakeSettings s;
  s.voxel_mm = 1.5f;
  s.prune = prune;
  Template t;
  t.grid = bake(Sphere{}, sphere_samples(50), s);
  t.meta.landmarks["nose_tip"] = {Eigen::Vector3f(0, 0, 50), 0.75f};
  t.meta.source_name = "sphere.ply";
  t.meta.source_hash = 42;
  return t;
}

TEST(TemplateFormatV1, ReadExactlyAsTheCurrentLayout) {
  const Template full = sphere_template(false);
  const Template pruned = sphere_template(true);
  const std::string v1 = serialize_template_v1(full);
  ASSERT_EQ(template_format_version(v1), 1u);
  const Template read = deserialize_template(v1, "old.mpt");
  EXPECT_EQ(read.meta.landmarks.at("nose_tip").confidence, 0.75f);
  EXPECT_EQ(read.meta.source_name, "sphere.ply");
  EXPECT_EQ(read.grid.voxel_mm, pruned.grid.voxel_mm);
  EXPECT_EQ(read.grid.origin, pruned.grid.origin);
  // The 8^3 bricks may pad the box by one 4^3 brick a side; the samples are the same everywhere.
  EXPECT_GT(testing::compare_sphere_samples(read.grid, pruned.grid, 3, 20000, 6.0f), 4000);
  EXPECT_EQ(read.grid.brick_count(), pruned.grid.brick_count());
  // Written back in the current version, it reads back unchanged.
  const std::string v2 = serialize_template(read);
  EXPECT_EQ(template_format_version(v2), kTemplateFormatVersion);
  EXPECT_EQ(deserialize_template(v2, "new.mpt").grid.codes, read.grid.codes);
  EXPECT_LT(v2.size(), v1.size() / 2);
  std::printf("sphere R=50 h=1.5: version 1 %zu bytes, version 2 %zu bytes\n", v1.size(),
              v2.size());
}

TEST(TemplateFormatV1, MalformedOnesGiveParseErrors) {
  Template t;  // a 1 x 1 x 1 grid of one 8^3 brick in version 1
  t.grid.voxel_mm = 2.0f;
  t.grid.band_mm = 4.0f;
  t.grid.scale_mm = 4.0f / MPU_CODE_MAX;
  t.grid.bricks = {2, 2, 2};
  t.grid.brick_index.assign(8, MPU_EMPTY_BRICK);
  t.grid.brick_index[0] = 0;
  t.grid.codes.assign(MPU_BRICK_VOXELS, 5);
  const std::string good = serialize_template_v1(t);
  const Template read = deserialize_template(good, "one.mpt");
  EXPECT_EQ(read.grid.bricks, t.grid.bricks);
  EXPECT_EQ(read.grid.codes, t.grid.codes);
  auto reseal = [](std::string& s) {
    const std::string payload = s.substr(20);
    std::string crc;
    testing::put_le(crc, crc32(payload), 4);
    s.replace(16, 4, crc);
  };
  constexpr std::size_t kIndex = 20 + 36, kCount = kIndex + 4, kCodes = kCount + 4;
  struct Case {
    const char* what;
    std::size_t at;
    std::uint32_t value;
    const char* message;
  };
  const Case cases[] = {
      {"index entry out of range", kIndex, 1, "brick index entry 1 out of range (brick count 1)"},
      {"index entry below -1", kIndex, 0xFFFFFFFEu, "brick index entry -2 out of range"},
      {"unreferenced brick", kIndex, 0xFFFFFFFFu, "references 0 of 1 bricks"},
      {"absurd brick count", kCount, 0xFFFFFFF0u, "too large"},
      {"brick count beyond the bytes", kCount, 100000, "truncated: bricks needs"},
      {"a valid -128", kCodes, 0x80808080u, "a valid voxel holds the code -128"},
      {"too large to convert", 20 + 24, 40000, "version 1 brick count 40000 too large to convert"},
      {"a zero count beside others", 20 + 28, 0, "all zero or none"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    std::string bad = good;
    std::string value;
    testing::put_le(value, c.value, 4);
    bad.replace(c.at, 4, value);
    reseal(bad);
    testing::expect_error([&] { deserialize_template(bad, "old.mpt"); }, ErrorKind::kParse,
                          c.message);
  }
  for (std::size_t n = 0; n < good.size(); n += 3) {
    EXPECT_THROW(deserialize_template(std::string_view(good).substr(0, n), "t"), Error);
  }
}

}  // namespace
}  // namespace mpuface
