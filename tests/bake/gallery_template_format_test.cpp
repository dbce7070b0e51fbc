// The binary template format (gallery/bake/template_format.cpp): checksums, an exact round trip,
// the byte layout, and a table of corrupt inputs with the errors they must give.
#include <gtest/gtest.h>

#include <cstring>
#include <functional>

#include "bake/template.hpp"
#include "test_util.hpp"

namespace mpuface {
namespace {

constexpr std::size_t kHeader = 20;  // magic, version, payload length, CRC

// A small template: a 3 x 2 x 1 index with two bricks, landmarks and every meta field set.
Template small_template() {
  Template t;
  TemplateGrid& g = t.grid;
  g.voxel_mm = 1.5f;
  g.band_mm = 6.0f;
  g.scale_mm = 6.0f / MPU_CODE_MAX;
  g.origin = Eigen::Vector3f(-12.0f, 8.25f, -1e-3f);
  g.bricks = {3, 2, 1};
  g.brick_index = {-1, 0, -1, 1, -1, -1};
  g.codes.resize(2 * MPU_BRICK_VOXELS);
  for (std::size_t i = 0; i < g.codes.size(); ++i) {
    g.codes[i] = static_cast<std::int8_t>(static_cast<int>(i * 37 % 255) - 127);
  }
  g.codes[5] = static_cast<std::int8_t>(MPU_CODE_INVALID);
  t.meta.landmarks["nose_tip"] = {Eigen::Vector3f(0.5f, -1.25f, 30.0f), 0.9f};
  t.meta.landmarks["left_eye_inner"] = {Eigen::Vector3f(-15.0f, 30.0f, 10.0f), 0.0f};
  t.meta.canonical << 0, -1, 0, 10, 1, 0, 0, -2.5f, 0, 0, 1, 3, 0, 0, 0, 1;
  t.meta.mpu.epsilon_mm = 0.15;
  t.meta.mpu.max_level = 9;
  t.meta.mpu.sharp = true;
  t.meta.mpu.min_points = 1234;
  t.meta.source_hash = 0x0123456789ABCDEFull;
  t.meta.source_name = "subject 07/scan.abs";
  return t;
}

std::uint32_t get_u32(const std::string& s, std::size_t at) {
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= std::uint32_t(std::uint8_t(s[at + i])) << (8 * i);
  return v;
}

void put_u32(std::string& s, std::size_t at, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) s[at + i] = static_cast<char>(v >> (8 * i));
}

// Rewrites the payload length and CRC so that a payload edit reaches the payload checks.
void reseal(std::string& s) {
  const std::uint64_t length = s.size() - kHeader;
  for (int i = 0; i < 8; ++i) s[8 + i] = static_cast<char>(length >> (8 * i));
  put_u32(s, 16, crc32(std::string_view(s).substr(kHeader)));
}

TEST(TemplateFormat, Checksums) {
  EXPECT_EQ(crc32("123456789"), 0xCBF43926u);
  EXPECT_EQ(crc32(""), 0u);
  EXPECT_EQ(crc32("The quick brown fox jumps over the lazy dog"), 0x414FA339u);
  EXPECT_EQ(fnv1a64(""), 0xCBF29CE484222325ull);
  EXPECT_EQ(fnv1a64("a"), 0xAF63DC4C8601EC8Cull);
  EXPECT_EQ(fnv1a64("foobar"), 0x85944171F73967E8ull);
}

TEST(TemplateFormat, RoundTripIsExact) {
  const Template t = small_template();
  const std::string bytes = serialize_template(t);
  const Template u = deserialize_template(bytes, "face.mpt");
  EXPECT_EQ(u.grid.voxel_mm, t.grid.voxel_mm);
  EXPECT_EQ(u.grid.band_mm, t.grid.band_mm);
  EXPECT_EQ(u.grid.scale_mm, t.grid.scale_mm);
  EXPECT_EQ(u.grid.origin, t.grid.origin);
  EXPECT_EQ(u.grid.bricks, t.grid.bricks);
  EXPECT_EQ(u.grid.brick_index, t.grid.brick_index);
  EXPECT_EQ(u.grid.codes, t.grid.codes);
  ASSERT_EQ(u.meta.landmarks.size(), 2u);
  EXPECT_EQ(u.meta.landmarks.at("nose_tip").position, t.meta.landmarks.at("nose_tip").position);
  EXPECT_EQ(u.meta.landmarks.at("nose_tip").confidence, 0.9f);
  EXPECT_EQ(u.meta.canonical, t.meta.canonical);
  EXPECT_EQ(u.meta.mpu.epsilon_mm, 0.15);
  EXPECT_EQ(u.meta.mpu.max_level, 9);
  EXPECT_EQ(u.meta.mpu.alpha, t.meta.mpu.alpha);
  EXPECT_EQ(u.meta.mpu.n_min, t.meta.mpu.n_min);
  EXPECT_EQ(u.meta.mpu.lambda, t.meta.mpu.lambda);
  EXPECT_EQ(u.meta.mpu.max_growth_steps, t.meta.mpu.max_growth_steps);
  EXPECT_EQ(u.meta.mpu.root_scale, t.meta.mpu.root_scale);
  EXPECT_TRUE(u.meta.mpu.sharp);
  EXPECT_EQ(u.meta.mpu.min_points, 1234u);
  EXPECT_EQ(u.meta.source_hash, t.meta.source_hash);
  EXPECT_EQ(u.meta.source_name, t.meta.source_name);
  EXPECT_EQ(serialize_template(u), bytes);  // byte for byte

  const Template empty;  // no bricks at all
  EXPECT_EQ(serialize_template(deserialize_template(serialize_template(empty), "e")),
            serialize_template(empty));
}

TEST(TemplateFormat, LittleEndianLayout) {
  const std::string s = serialize_template(small_template());
  EXPECT_EQ(s.substr(0, 4), "MPUT");
  EXPECT_EQ(get_u32(s, 4), kTemplateFormatVersion);
  EXPECT_EQ(std::string(s.data() + 4, 4), std::string("\x02\x00\x00\x00", 4));
  EXPECT_EQ(get_u32(s, 8), s.size() - kHeader);
  EXPECT_EQ(get_u32(s, 12), 0u);
  EXPECT_EQ(get_u32(s, 16), crc32(std::string_view(s).substr(kHeader)));
  float voxel;
  const std::uint32_t bits = get_u32(s, kHeader);
  std::memcpy(&voxel, &bits, 4);
  EXPECT_EQ(voxel, 1.5f);
  EXPECT_EQ(get_u32(s, kHeader + 24), 3u);  // bricks[0]
  EXPECT_EQ(get_u32(s, kHeader + 36), 2u);  // brick count
  EXPECT_EQ(get_u32(s, kHeader + 40), 1u);  // brick 0 at cell 1
  EXPECT_EQ(get_u32(s, kHeader + 44), 3u);  // brick 1 at cell 3
  EXPECT_EQ(template_format_version(s), kTemplateFormatVersion);
  EXPECT_EQ(template_format_version("MPUT"), 0u);
  EXPECT_EQ(template_format_version("XPUT\x01\x00\x00\x00"), 0u);
}

struct Corruption {
  const char* what;
  std::function<void(std::string&)> edit;
  const char* message;
};

TEST(TemplateFormat, CorruptInputsGiveParseErrors) {
  constexpr std::size_t kBricks = kHeader + 24, kCount = kHeader + 36, kCells = kCount + 4;
  const std::vector<Corruption> table = {
      {"empty", [](std::string& s) { s.clear(); }, "truncated: header"},
      {"short header", [](std::string& s) { s.resize(12); }, "truncated: header"},
      {"magic", [](std::string& s) { s[0] = 'X'; }, "bad magic"},
      {"newer version", [](std::string& s) { put_u32(s, 4, 3); },
       "template format version 3 unsupported (this build reads versions 1 to 2)"},
      {"version 0", [](std::string& s) { put_u32(s, 4, 0); }, "version 0 unsupported"},
      {"truncated payload", [](std::string& s) { s.pop_back(); }, "truncated: payload of"},
      {"trailing bytes", [](std::string& s) { s += "xx"; }, "2 trailing bytes"},
      {"flipped byte", [](std::string& s) { s[kCells + 100] ^= 0x10; }, "CRC mismatch"},
      {"bad crc", [](std::string& s) { put_u32(s, 16, get_u32(s, 16) + 1); }, "CRC mismatch"},
      {"voxel size",
       [](std::string& s) {
         put_u32(s, kHeader, 0);
         reseal(s);
       },
       "voxel size"},
      {"negative bricks",
       [](std::string& s) {
         put_u32(s, kBricks, 0xFFFFFFFF);
         reseal(s);
       },
       "brick count -1 out of range"},
      {"huge index",
       [](std::string& s) {
         put_u32(s, kBricks, 60000);
         put_u32(s, kBricks + 4, 60000);
         reseal(s);
       },
       "cells too large"},
      {"a zero count beside others",
       [](std::string& s) {
         put_u32(s, kBricks, 0);
         reseal(s);
       },
       "brick counts 0 x 2 x 1: all zero or none"},
      {"more bricks than cells",
       [](std::string& s) {
         put_u32(s, kCount, 7);
         reseal(s);
       },
       "brick count 7 out of range (6 cells)"},
      {"cell out of order",
       [](std::string& s) {
         put_u32(s, kCells + 4, 1);
         reseal(s);
       },
       "brick 1 at cell 1 out of order"},
      {"cell beyond the index",
       [](std::string& s) {
         put_u32(s, kCells + 4, 6);
         reseal(s);
       },
       "brick 1 at cell 6 beyond the index (6 cells)"},
      {"huge brick count",
       [](std::string& s) {
         put_u32(s, kBricks, 60000);
         put_u32(s, kCount, 100000);
         reseal(s);
       },
       "truncated: bricks needs"},
      {"absurd brick count",
       [](std::string& s) {
         put_u32(s, kCount, 0xFFFFFFF0u);
         reseal(s);
       },
       "out of range"},
      {"cut meta",
       [](std::string& s) {
         s.resize(s.size() - 5);
         reseal(s);
       },
       "truncated: source name"},
      {"landmark count",
       [](std::string& s) {
         put_u32(s, kCells + 2 * 4 + 2 * MPU_BRICK_VOXELS, 0x7FFFFFFF);
         reseal(s);
       },
       "truncated: landmarks"},
      {"extra payload",
       [](std::string& s) {
         s += '\0';
         reseal(s);
       },
       "1 unread bytes"},
  };
  const std::string good = serialize_template(small_template());
  ASSERT_NO_THROW(deserialize_template(good, "face.mpt"));
  for (const Corruption& c : table) {
    SCOPED_TRACE(c.what);
    std::string bad = good;
    c.edit(bad);
    testing::expect_error([&] { deserialize_template(bad, "face.mpt"); }, ErrorKind::kParse,
                          c.message);
    testing::expect_error([&] { deserialize_template(bad, "face.mpt"); }, ErrorKind::kParse,
                          "face.mpt: ");
  }
}

TEST(TemplateFormat, EveryTruncationAndByteFlipIsAnErrorNotACrash) {
  const std::string good = serialize_template(small_template());
  for (std::size_t n = 0; n < good.size(); ++n) {
    EXPECT_THROW(deserialize_template(std::string_view(good).substr(0, n), "t"), Error);
  }
  for (std::size_t i = 0; i < good.size(); i += 7) {
    std::string bad = good;
    bad[i] = static_cast<char>(bad[i] ^ 0x5A);
    if (i >= kHeader) reseal(bad);  // past the CRC: reaches the field checks
    try {
      deserialize_template(bad, "t");
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::kParse) << e.what();
    }
  }
}

}  // namespace
}  // namespace mpuface
