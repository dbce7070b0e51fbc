// The Bosphorus .bnt reader: a committed known-answer file, files built here byte by byte, and
// every malformed header or payload an error naming the file.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "io/readers.hpp"
#include "mpuface/scan_io.hpp"
#include "test_util.hpp"

namespace mpuface::io {
namespace {

using mpuface::testing::expect_error;

template <typename T>
void put(std::string& out, T value) {
  char raw[sizeof(T)];
  std::memcpy(raw, &value, sizeof(T));  // the test machines are little-endian, as the format
  out.append(raw, sizeof(T));
}

// nrows x ncols pixels, x = i, y = -i, z = 100 + i, background where z is zmin (-1e9).
std::string bnt(std::uint16_t rows, std::uint16_t cols, const std::vector<int>& background = {},
                const std::string& image = "face.png", std::int64_t count = -1) {
  const double zmin = -1e9;
  std::string out;
  put(out, rows);
  put(out, cols);
  put(out, zmin);
  put(out, static_cast<std::uint16_t>(image.size()));
  out += image;
  const std::uint32_t n = rows * cols;
  put(out, static_cast<std::uint32_t>(count >= 0 ? count : n * 5));
  for (int plane = 0; plane < 5; ++plane) {
    for (std::uint32_t i = 0; i < n; ++i) {
      double v = plane == 0 ? i : plane == 1 ? -double(i) : plane == 2 ? 100.0 + i : 0.5;
      if (plane == 2 && std::find(background.begin(), background.end(), int(i)) != background.end())
        v = zmin;
      put(out, v);
    }
  }
  return out;
}

TEST(IoBnt, KnownAnswerFile) {
  const std::string path = std::string(MPUFACE_SOURCE_DIR) + "/tests/fuzz/corpus/bnt/tiny_3x4.bnt";
  std::ifstream in(path, std::ios::binary);
  ASSERT_TRUE(in) << path;
  std::stringstream bytes;
  bytes << in.rdbuf();
  EXPECT_EQ(detect_format(path, bytes.str()), ScanFormat::kBnt);
  const Scan s = read_bnt(bytes.str(), path);
  // 3 x 4 pixels, 1 and 6 background: x = 1.5 i - 2, y = 10 - 1.25 i, z = -50 + 0.5 i.
  ASSERT_EQ(s.points.size(), 10u);
  EXPECT_TRUE(s.triangles.empty());
  EXPECT_FALSE(s.has_normals());
  std::size_t k = 0;
  for (int i = 0; i < 12; ++i) {
    if (i == 1 || i == 6) continue;
    EXPECT_EQ(s.points[k].x(), 1.5f * i - 2) << i;
    EXPECT_EQ(s.points[k].y(), 10 - 1.25f * i) << i;
    EXPECT_EQ(s.points[k].z(), -50 + 0.5f * i) << i;
    ++k;
  }
}

TEST(IoBnt, BuiltFilesAndTheFormatTable) {
  const Scan s = read_bnt(bnt(2, 3, {0, 5}), "a.bnt");
  ASSERT_EQ(s.points.size(), 4u);
  EXPECT_EQ(s.points[0].x(), 1.0f);
  EXPECT_EQ(s.points[3].z(), 104.0f);
  EXPECT_EQ(format_from_extension("scan.BNT"), ScanFormat::kBnt);
  EXPECT_STREQ(format_name(ScanFormat::kBnt), "BNT");
  EXPECT_EQ(parse_scan(bnt(1, 2), ScanFormat::kBnt, "b.bnt").points.size(), 2u);
  EXPECT_EQ(read_bnt(bnt(1, 1, {}, ""), "empty_name.bnt").points.size(), 1u);
}

TEST(IoBnt, MalformedFilesNameTheFileAndTheFault) {
  expect_error([] { read_bnt("", "e.bnt"); }, ErrorKind::kParse, "e.bnt");
  expect_error([] { read_bnt(std::string("\x02\x00", 2), "short.bnt"); }, ErrorKind::kParse,
               "ncols");
  const std::string good = bnt(2, 2);
  expect_error([&] { read_bnt(good.substr(0, 15), "name.bnt"); }, ErrorKind::kParse, "image name");
  expect_error([&] { read_bnt(good.substr(0, good.size() - 8), "cut.bnt"); }, ErrorKind::kParse,
               "five planes");
  expect_error([] { read_bnt(bnt(2, 2, {}, "x.png", 19), "count.bnt"); }, ErrorKind::kParse,
               "is not nrows x ncols x 5 = 20");
  expect_error([] { read_bnt(bnt(0, 4), "empty.bnt"); }, ErrorKind::kParse, "grid is empty");
  expect_error(
      [] {
        read_bnt(bnt(1, 2, {0, 1}), "bg.bnt");
      },
      ErrorKind::kParse, "every pixel is background");
  // A huge claimed count is refused before anything is allocated.
  expect_error([] { read_bnt(bnt(1, 1, {}, "x", 0xfffffffb), "huge.bnt"); }, ErrorKind::kParse,
               "huge.bnt");
  std::string nan = bnt(1, 2);
  const double bad = std::numeric_limits<double>::quiet_NaN();
  std::memcpy(nan.data() + nan.size() - 10 * 8 + 8, &bad, 8);  // x of pixel 1
  expect_error([&] { read_bnt(nan, "nan.bnt"); }, ErrorKind::kParse, "not finite");
}

}  // namespace
}  // namespace mpuface::io
