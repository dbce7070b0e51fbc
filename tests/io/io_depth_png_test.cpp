#include <string>
#include <vector>

#include <png.h>
#include <Eigen/Geometry>

#include "depth_png_test_util.hpp"
#include "io/readers.hpp"
#include "mpuface/scan_io.hpp"
#include "test_util.hpp"

namespace mpuface::io {
namespace {

using mpuface::testing::expect_error;
using mpuface::testing::write_png;

const CameraIntrinsics kCamera{525.0, 520.5, 3.25, 1.75, 0.25};

Eigen::Vector3f expected_point(int u, int v, std::uint16_t value, const CameraIntrinsics& k) {
  const double d = value * k.scale;
  return {static_cast<float>((u - k.cx) * d / k.fx), static_cast<float>(-(v - k.cy) * d / k.fy),
          static_cast<float>(-d)};
}

// 8 x 4 pixels: a slanted plane around 4000 units (1000 mm at scale 0.25), holes where 0.
std::vector<std::uint16_t> depth_values() {
  std::vector<std::uint16_t> values;
  for (int v = 0; v < 4; ++v) {
    for (int u = 0; u < 8; ++u) values.push_back(static_cast<std::uint16_t>(4000 + 3 * u + 5 * v));
  }
  values[0] = 0;
  values[13] = 0;
  return values;
}

TEST(DepthPng, BackProjectsEveryValidPixelExactly) {
  const std::vector<std::uint16_t> values = depth_values();
  for (const bool interlaced : {false, true}) {
    const Scan scan =
        read_depth_png(write_png(8, values, 16, PNG_COLOR_TYPE_GRAY, interlaced), "d.png", kCamera);
    std::vector<Eigen::Vector3f> expected;
    for (int v = 0; v < 4; ++v) {
      for (int u = 0; u < 8; ++u) {
        const std::uint16_t value = values[static_cast<std::size_t>(v * 8 + u)];
        if (value != 0) expected.push_back(expected_point(u, v, value, kCamera));
      }
    }
    EXPECT_EQ(scan.points, expected);
    EXPECT_FALSE(scan.has_normals());
    // 7 x 3 cells, 42 triangles: one lost in the cell at pixel 0, one in each of the 4 at 13.
    EXPECT_EQ(scan.triangles.size(), 42u - 1 - 4);
    for (const Triangle& t : scan.triangles) {
      const Eigen::Vector3f& a = scan.points[t[0]];
      EXPECT_GT((scan.points[t[1]] - a).cross(scan.points[t[2]] - a).z(), 0.0f);
    }
  }
}

TEST(DepthPng, EightBitAndSniffedThroughParseScan) {
  std::vector<std::uint16_t> values(12, 200);
  values[5] = 0;
  const std::string png = write_png(4, values, 8);
  EXPECT_EQ(sniff_format(png), ScanFormat::kPng);
  EXPECT_EQ(format_from_extension("depth.PNG"), ScanFormat::kPng);
  ScanReadOptions options;
  options.intrinsics = CameraIntrinsics{100, 100, 1.5, 1, 1.0};
  const Scan scan = parse_scan(png, sniff_format(png), "d8.png", options);
  ASSERT_EQ(scan.points.size(), 11u);
  EXPECT_EQ(scan.points[0], expected_point(0, 0, 200, *options.intrinsics));
  EXPECT_EQ(scan.points[5], expected_point(2, 1, 200, *options.intrinsics));  // pixel 6
  // units: scale in metres a depth unit.
  options.intrinsics->scale = 0.001;
  options.units = LengthUnit::kMetre;
  const Scan metres = parse_scan(png, ScanFormat::kPng, "d8.png", options);
  EXPECT_NEAR(metres.points[0].z(), -200.0f, 1e-3f);
}

TEST(DepthPng, NoTriangleAcrossADepthJump) {
  // 6 x 3 pixels: left columns 1000 mm, right 1400 mm.
  std::vector<std::uint16_t> values;
  for (int v = 0; v < 3; ++v) {
    for (int u = 0; u < 6; ++u) values.push_back(u < 3 ? 1000 : 1400);
  }
  const Scan scan = read_depth_png(write_png(6, values), "j.png", CameraIntrinsics{500, 500, 3, 1});
  EXPECT_EQ(scan.triangles.size(), 2u * 2 * 2 + 2u * 2 * 2);  // 2 x 2 cells a side
  for (const Triangle& t : scan.triangles) {
    const bool near = scan.points[t[0]].z() > -1200.0f;
    for (const std::uint32_t v : t) EXPECT_EQ(scan.points[v].z() > -1200.0f, near);
  }
}

TEST(DepthPng, MissingIntrinsicsIsAUsageErrorNamingTheFileAndOption) {
  const std::string png = write_png(4, std::vector<std::uint16_t>(8, 900));
  expect_error([&] { read_depth_png(png, "face.png", std::nullopt); }, ErrorKind::kUsage,
               "face.png: a depth image needs the camera intrinsics: pass --intrinsics "
               "fx,fy,cx,cy[,scale]");
  expect_error([&] { parse_scan(png, ScanFormat::kPng, "face.png"); }, ErrorKind::kUsage,
               "--intrinsics");
}

TEST(DepthPng, RefusesWhatIsNotADepthImage) {
  const auto refused = [](const std::string& bytes, const std::string& fragment) {
    SCOPED_TRACE(fragment);
    expect_error([&] { read_depth_png(bytes, "x.png", kCamera); }, ErrorKind::kParse, fragment);
  };
  refused(write_png(2, std::vector<std::uint16_t>(12, 7), 8, PNG_COLOR_TYPE_RGB),
          "x.png: a depth image must be greyscale without alpha (PNG colour type 0), this one has "
          "colour type 2");
  const std::string good = write_png(4, std::vector<std::uint16_t>(8, 900));
  refused(good.substr(0, good.size() - 20), "x.png: not a readable PNG (image data)");
  refused(good.substr(0, 20), "x.png: not a readable PNG (header)");
  refused("\x89PNG\r\n\x1a\njunk", "not a readable PNG");
  refused("not a png at all", "not a readable PNG (header)");
  refused(write_png(4, std::vector<std::uint16_t>(8, 0)), "no valid pixels: every depth is 0");
}

}  // namespace
}  // namespace mpuface::io
