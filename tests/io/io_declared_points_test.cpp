// declared_points (mpuface/scan_io.hpp): the point count a scan's header declares, read before
// anything is decoded, for the formats that declare one (PLY, PCD, depth PNG); nothing for the
// others or for a header that does not parse. And the PLY reader's reservations stay within a
// small multiple of its input, whatever the header claims.
#include <gtest/gtest.h>

#include "depth_png_test_util.hpp"
#include "mpuface/error.hpp"
#include "mpuface/scan_io.hpp"

namespace mpuface {
namespace {

TEST(IoDeclaredPoints, ReadFromTheHeaderAlone) {
  // 3,000,000 vertices claimed, none there: only the header is read.
  const std::string ply =
      "ply\nformat binary_little_endian 1.0\nelement vertex 3000000\nproperty float x\n"
      "property float y\nproperty float z\nend_header\n";
  EXPECT_EQ(declared_points(ply, ScanFormat::kPly), 3000000u);
  EXPECT_EQ(declared_points(ply, ScanFormat::kUnknown), 3000000u);  // sniffed
  const std::string ascii =
      "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
      "property float z\nend_header\n0 0 0\n1 1 1\n";
  EXPECT_EQ(declared_points(ascii, ScanFormat::kPly), 2u);
  const std::string pcd =
      "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 640\nHEIGHT 480\n"
      "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 307200\nDATA binary\n";
  EXPECT_EQ(declared_points(pcd, ScanFormat::kPcd), 307200u);
  const std::string png = testing::write_png(4, std::vector<std::uint16_t>(4 * 3, 1000));
  EXPECT_EQ(declared_points(png, ScanFormat::kPng), 12u);
}

TEST(IoDeclaredPoints, NothingWithoutADeclaredCount) {
  EXPECT_FALSE(declared_points("v 0 0 0\nv 1 0 0\n", ScanFormat::kObj));
  EXPECT_FALSE(declared_points("0 0 0\n", ScanFormat::kXyz));
  EXPECT_FALSE(declared_points("ply\nformat nonsense\n", ScanFormat::kPly));  // bad header
  EXPECT_FALSE(declared_points("", ScanFormat::kUnknown));
  EXPECT_FALSE(declared_points("\x89PNG\r\n\x1a\n", ScanFormat::kPng));  // cut short
}

TEST(IoDeclaredPoints, FaceCountsBeyondTheInputAreRefusedNotReserved) {
  // A header claiming 10^9 faces over a 12-byte body: refused as truncated, never reserved.
  const std::string ply =
      "ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty float x\n"
      "property float y\nproperty float z\nelement face 1000000000\n"
      "property list uchar int vertex_indices\nend_header\n" +
      std::string(12, '\0');
  try {
    (void)parse_scan(ply, ScanFormat::kPly, "claims.ply");
    FAIL() << "parsed";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("truncated"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace mpuface
