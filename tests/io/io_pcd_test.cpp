#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "io/readers.hpp"
#include "mpuface/scan_io.hpp"
#include "pcd_test_util.hpp"
#include "test_util.hpp"

namespace mpuface::io {
namespace {

using mpuface::testing::expect_error;
using mpuface::testing::PcdCloud;
using mpuface::testing::PcdFieldSpec;

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// Seven points in metres-like values with normals, fields in a shuffled order among others.
PcdCloud sample_cloud(bool normals) {
  PcdCloud c;
  c.fields = {{"rgb", 'F', 4, 1}, {"y", 'F', 4, 1}, {"intensity", 'U', 2, 1}, {"x", 'F', 8, 1},
              {"_", 'U', 1, 3},   {"z", 'F', 4, 1}, {"fpfh", 'F', 4, 5}};
  if (normals) {
    c.fields.insert(c.fields.end(), {{"normal_x", 'F', 4, 1},
                                     {"normal_z", 'F', 8, 1},
                                     {"curvature", 'F', 4, 1},
                                     {"normal_y", 'F', 4, 1}});
  }
  c.width = 7;
  for (int i = 0; i < 7; ++i) {
    const auto f = static_cast<float>(i);
    c.points.emplace_back(f / 3.0f - 1.0f, 2.5e-7f * f, -0.987654f + f * f);
    c.normals.push_back(Eigen::Vector3f(f, 1.0f - f, 0.5f).normalized());
  }
  return c;
}

void expect_cloud(const Scan& scan, const PcdCloud& c, bool normals) {
  EXPECT_EQ(scan.points, c.points);
  if (normals) {
    ASSERT_EQ(scan.normals.size(), c.normals.size());
    for (std::size_t i = 0; i < c.normals.size(); ++i) {
      EXPECT_LT((scan.normals[i] - c.normals[i]).norm(), 1e-6f) << i;
    }
  } else {
    EXPECT_FALSE(scan.has_normals());
  }
  EXPECT_TRUE(scan.triangles.empty());  // HEIGHT 1: not organised
}

TEST(PcdReader, AsciiBinaryAndCompressedRoundTrips) {
  for (const bool normals : {false, true}) {
    SCOPED_TRACE(normals ? "normals" : "points");
    const PcdCloud c = sample_cloud(normals);
    expect_cloud(read_pcd(testing::write_pcd_ascii(c), "a.pcd"), c, normals);
    expect_cloud(read_pcd(testing::write_pcd_binary(c), "b.pcd"), c, normals);
    const std::string soa = testing::pcd_soa(c);
    expect_cloud(
        read_pcd(testing::write_pcd_compressed(c, testing::lzf_literals(soa), soa.size()), "c.pcd"),
        c, normals);
    const std::string packed = testing::lzf_compress(soa);
    EXPECT_LT(packed.size(), soa.size());  // back references were used
    expect_cloud(read_pcd(testing::write_pcd_compressed(c, packed, soa.size()), "c.pcd"), c,
                 normals);
  }
}

TEST(PcdReader, ReadsThroughParseScanBySniffingAndExtension) {
  const PcdCloud c = sample_cloud(false);
  const std::string bytes = testing::write_pcd_binary(c);
  EXPECT_EQ(sniff_format(bytes), ScanFormat::kPcd);
  EXPECT_EQ(sniff_format("VERSION .7\nFIELDS x y z\n"), ScanFormat::kPcd);
  EXPECT_EQ(format_from_extension("scan.PCD"), ScanFormat::kPcd);
  EXPECT_EQ(parse_scan(bytes, sniff_format(bytes), "s.pcd").points, c.points);
  // PCL's defaults for a minimal header: no VERSION, COUNT or VIEWPOINT.
  const Scan minimal = read_pcd(
      "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA ascii\n1 2 3\n4 5 "
      "6\n",
      "m.pcd");
  EXPECT_EQ(minimal.points, (std::vector<Eigen::Vector3f>{{1, 2, 3}, {4, 5, 6}}));
}

TEST(PcdReader, DropsNanAndInfinitePoints) {
  PcdCloud c = sample_cloud(true);
  c.points[1].x() = kNaN;
  c.points[4].z() = std::numeric_limits<float>::infinity();
  std::vector<Eigen::Vector3f> kept;
  for (std::size_t i = 0; i < c.points.size(); ++i) {
    if (i != 1 && i != 4) kept.push_back(c.points[i]);
  }
  for (const std::string& bytes : {testing::write_pcd_ascii(c), testing::write_pcd_binary(c)}) {
    const Scan scan = read_pcd(bytes, "nan.pcd");
    EXPECT_EQ(scan.points, kept);
    EXPECT_EQ(scan.normals.size(), kept.size());
  }
  // A NaN normal on a kept point: the scan keeps its points and drops every normal.
  c.normals[2].y() = kNaN;
  EXPECT_FALSE(read_pcd(testing::write_pcd_binary(c), "n.pcd").has_normals());
  for (Eigen::Vector3f& p : c.points) p.y() = kNaN;
  expect_error([&] { read_pcd(testing::write_pcd_binary(c), "all.pcd"); }, ErrorKind::kParse,
               "all.pcd: no valid points: all 7 have a NaN");
}

TEST(PcdReader, HeaderErrorsNameTheLine) {
  const auto header = [](const std::string& fields, const std::string& sizes,
                         const std::string& types, const std::string& rest = "") {
    return "# .PCD v0.7\nVERSION 0.7\nFIELDS " + fields + "\nSIZE " + sizes + "\nTYPE " + types +
           "\n" + rest + "WIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA ascii\n1 2 3\n";
  };
  const auto refused = [](const std::string& bytes, const std::string& fragment) {
    SCOPED_TRACE(fragment);
    expect_error([&] { read_pcd(bytes, "h.pcd"); }, ErrorKind::kParse, fragment);
  };
  refused(header("x y x", "4 4 4", "F F F"), "h.pcd: line 3: field 'x' appears twice");
  refused(header("x y", "4 4", "F F"), "line 3: no field 'z'");
  refused(header("x y z", "4 4", "F F F"), "line 4: SIZE has 2 values for 3 FIELDS");
  refused(header("x y z", "4 4 4", "F F U"), "field 'z' must be a float");
  refused(header("x y z", "4 4 2", "F F F"), "SIZE 2 of F field 'z'");
  refused(header("x y z", "4 4 4", "F F Q"), "TYPE 'Q' of field 'z' is not F, I or U");
  refused(header("x y z normal_x", "4 4 4 4", "F F F F"), "need all of normal_x, normal_y");
  refused(header("x y z", "4 4 4", "F F F", "COUNT 1 2 1\n"), "field 'y' must be a float");
  refused(header("x y z", "4 4 4", "F F F", "COLOR 1\n"),
          "line 6: unknown PCD header line 'COLOR'");
  refused(header("x y z", "4 4 4", "F F F", "SIZE 4 4 4\n"), "line 6: SIZE appears twice");
  refused(header("x y z", "4 4 4", "F F F", "VIEWPOINT 0 0 0\n"), "VIEWPOINT needs 7 values");
  refused(
      "VERSION 0.9\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA "
      "ascii\n1 2 3\n",
      "line 1: unsupported PCD version '0.9'");
  refused("FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 2\nHEIGHT 2\nPOINTS 3\nDATA ascii\n",
          "line 6: POINTS 3 is not WIDTH x HEIGHT = 2 x 2");
  refused("FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nPOINTS 1\nDATA ascii\n1 2 3\n",
          "h.pcd: the PCD header lacks HEIGHT");
  refused("FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA lz4\n",
          "line 7: unknown DATA encoding 'lz4'");
  refused("FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\n", "the PCD header has no DATA line");
}

TEST(PcdReader, UnknownFieldsOfAnyTypeAreSkipped) {
  PcdCloud c = sample_cloud(false);
  c.fields = {{"label", 'I', 1, 1}, {"x", 'F', 4, 1}, {"hist", 'U', 8, 4},
              {"y", 'F', 4, 1},     {"w", 'I', 2, 3}, {"z", 'F', 8, 1}};
  EXPECT_EQ(read_pcd(testing::write_pcd_binary(c), "u.pcd").points, c.points);
  EXPECT_EQ(read_pcd(testing::write_pcd_ascii(c), "u.pcd").points, c.points);
}

TEST(PcdReader, TruncatedOrMalformedData) {
  const PcdCloud c = sample_cloud(true);
  const std::string binary = testing::write_pcd_binary(c);
  expect_error([&] { read_pcd(binary.substr(0, binary.size() - 1), "t.pcd"); }, ErrorKind::kParse,
               "truncated: binary data of 7 points x");
  std::string ascii = testing::write_pcd_ascii(c);
  const std::size_t last_line = ascii.rfind('\n', ascii.size() - 2);
  expect_error([&] { read_pcd(ascii.substr(0, last_line + 1), "t.pcd"); }, ErrorKind::kParse,
               "unexpected end of file after 6 of POINTS 7 points");
  expect_error([&] { read_pcd(ascii + "1 2 3\n", "t.pcd"); }, ErrorKind::kParse,
               "more data after the POINTS 7 points");
  const std::string bad =
      "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 2\nHEIGHT 1\nPOINTS 2\n"
      "DATA ascii\n1 2 3\n4 five 6\n";
  expect_error([&] { read_pcd(bad, "t.pcd"); }, ErrorKind::kParse,
               "t.pcd: line 9: field 'y' of point 1 is not a number: 'five'");
  expect_error([&] { read_pcd(bad.substr(0, bad.size() - 9) + "4 5      \n", "t.pcd"); },
               ErrorKind::kParse, "line 9: point 1 has 2 values, the fields have 3");
  // A header that claims far more points than the bytes hold is refused before allocating.
  expect_error(
      [&] {
        read_pcd(
            "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 2000000000\nHEIGHT 1\nPOINTS "
            "2000000000\nDATA ascii\n1 2 3\n",
            "t.pcd");
      },
      ErrorKind::kParse, "header claims 2000000000 points");
}

TEST(PcdReader, CompressedSizesThatLie) {
  const PcdCloud c = sample_cloud(false);
  const std::string soa = testing::pcd_soa(c);
  const std::string lzf = testing::lzf_compress(soa);
  const std::string good = testing::write_pcd_compressed(c, lzf, soa.size());
  const std::size_t sizes = good.size() - lzf.size() - 8;  // where the two sizes start
  const auto with_sizes = [&](std::uint32_t compressed, std::uint32_t uncompressed) {
    return good.substr(0, sizes) + testing::u32_bytes(compressed) +
           testing::u32_bytes(uncompressed) + lzf;
  };
  const auto refused = [](const std::string& bytes, const std::string& fragment) {
    SCOPED_TRACE(fragment);
    expect_error([&] { read_pcd(bytes, "z.pcd"); }, ErrorKind::kParse, fragment);
  };
  const auto n = static_cast<std::uint32_t>(soa.size());
  const auto m = static_cast<std::uint32_t>(lzf.size());
  refused(with_sizes(m + 1, n), "compressed size " + std::to_string(m + 1) + " is more than the " +
                                    std::to_string(m) + " bytes that follow");
  refused(with_sizes(m, n + 4), "uncompressed size " + std::to_string(n + 4) + " is not POINTS 7");
  refused(with_sizes(m - 1, n), "LZF data");  // the stream cut short
  refused(with_sizes(1, n), "cannot come from 1 bytes of LZF data");
  refused(good.substr(0, sizes + 5), "binary_compressed data lacks its two sizes");
  // A stream that decompresses to fewer bytes than it claims.
  refused(testing::write_pcd_compressed(c, testing::lzf_literals(soa.substr(0, n - 4)), n),
          "bytes decompressed, the header says " + std::to_string(n));
}

// A plane seen by a pinhole camera at the origin (f = 500 px), 6 x 4 pixels, whose right half
// lies 300 mm behind the left: the grid is joined within each half and open across the jump.
PcdCloud depth_jump_cloud() {
  PcdCloud c;
  c.fields = {{"x", 'F', 4, 1}, {"y", 'F', 4, 1}, {"z", 'F', 4, 1}, {"rgb", 'U', 4, 1}};
  c.width = 6;
  c.height = 4;
  for (int v = 0; v < 4; ++v) {
    for (int u = 0; u < 6; ++u) {
      const float d = u < 3 ? 1000.0f : 1300.0f;
      c.points.emplace_back((static_cast<float>(u) - 2.5f) * d / 500.0f,
                            -(static_cast<float>(v) - 1.5f) * d / 500.0f, -d);
    }
  }
  c.points[7] = Eigen::Vector3f(kNaN, kNaN, kNaN);  // an invalid pixel: (row 1, column 1)
  return c;
}

TEST(PcdReader, OrganisedCloudIsTriangulatedAndOpenAcrossADepthJump) {
  const PcdCloud c = depth_jump_cloud();
  const Scan scan = read_pcd(testing::write_pcd_binary(c), "grid.pcd");
  ASSERT_EQ(scan.points.size(), 23u);
  std::size_t left = 0, right = 0;
  for (const Triangle& t : scan.triangles) {
    int near = 0;
    for (const std::uint32_t v : t) near += scan.points[v].z() > -1100.0f;
    EXPECT_TRUE(near == 0 || near == 3) << "a triangle across the depth jump";
    (near == 3 ? left : right) += 1;
    const Eigen::Vector3f& a = scan.points[t[0]];
    const Eigen::Vector3f n = (scan.points[t[1]] - a).cross(scan.points[t[2]] - a);
    EXPECT_GT(n.z(), 0.0f) << "faces away from the camera";
  }
  EXPECT_EQ(right, 12u);  // 2 x 3 full cells
  EXPECT_EQ(left, 8u);    // 12 less 4: the hole touches 4 cells, each keeps one triangle
  // The same cloud mirrored (columns right to left) still faces the camera.
  PcdCloud mirrored = c;
  for (Eigen::Vector3f& p : mirrored.points) p.x() = -p.x();
  const Scan m = read_pcd(testing::write_pcd_ascii(mirrored), "m.pcd");
  EXPECT_EQ(m.triangles.size(), scan.triangles.size());
  for (const Triangle& t : m.triangles) {
    const Eigen::Vector3f& a = m.points[t[0]];
    EXPECT_GT((m.points[t[1]] - a).cross(m.points[t[2]] - a).z(), 0.0f);
  }
}

}  // namespace
}  // namespace mpuface::io
