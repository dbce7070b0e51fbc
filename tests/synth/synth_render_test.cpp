// Renderer: shading of a sphere, point splats, markers, and the PNG writer.
#include <cstdint>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "synth/render.hpp"
#include "synth/scanner.hpp"
#include "synth_test_meshes.hpp"
#include "test_util.hpp"

namespace mpuface::synth {
namespace {

using mpuface::testing::expect_error;

Scan sphere_scan() {
  const RangeImage image = cast_range_image(testing::icosphere(50.0f, 4), CameraSettings{});
  return range_image_to_scan(image, 3.0f);
}

int brightness(const Image& image, int x, int y) {
  const std::size_t i = (static_cast<std::size_t>(y) * image.width + x) * 3;
  return image.rgb[i] + image.rgb[i + 1] + image.rgb[i + 2];
}

std::array<std::uint8_t, 3> pixel(const Image& image, int x, int y) {
  const std::size_t i = (static_cast<std::size_t>(y) * image.width + x) * 3;
  return {image.rgb[i], image.rgb[i + 1], image.rgb[i + 2]};
}

std::uint32_t big_endian(const std::string& bytes, std::size_t at) {
  std::uint32_t v = 0;
  for (std::size_t k = 0; k < 4; ++k) v = (v << 8) | static_cast<std::uint8_t>(bytes[at + k]);
  return v;
}

TEST(SynthRender, SphereIsBrighterTowardsTheLight) {
  const Scan scan = sphere_scan();
  RenderSettings settings;
  settings.width = 200;
  settings.light = Eigen::Vector3f(1, 0, 0.3f);  // from the right (+x)
  const Image image = render_scan(scan, {}, settings);
  ASSERT_EQ(image.width, 200);
  ASSERT_NEAR(image.height, 200, 1);
  ASSERT_EQ(image.rgb.size(), 3u * image.width * image.height);
  const int mid = image.height / 2;
  EXPECT_GT(brightness(image, 150, mid), brightness(image, 50, mid) + 100);
  EXPECT_GT(brightness(image, 100, mid), brightness(image, 50, mid));
  EXPECT_EQ(pixel(image, 1, 1), pixel(image, image.width - 2, image.height - 2));  // background
  EXPECT_NE(pixel(image, 1, 1), pixel(image, 100, mid));
}

TEST(SynthRender, VertexColoursAreUsed) {
  Scan scan = sphere_scan();
  scan.colors.assign(scan.points.size(), Rgb{0, 200, 0});
  const Image green = render_scan(scan, {}, RenderSettings{});
  const auto centre = pixel(green, green.width / 2, green.height / 2);
  EXPECT_EQ(centre[0], 0);
  EXPECT_GT(centre[1], 100);
  EXPECT_EQ(centre[2], 0);
  RenderSettings plain;
  plain.colour_by_vertex = false;
  const Image grey = render_scan(scan, {}, plain);
  EXPECT_GT(pixel(grey, grey.width / 2, grey.height / 2)[0], 100);
}

TEST(SynthRender, PointSetsAreSplatted) {
  Scan scan = sphere_scan();
  scan.triangles.clear();
  RenderSettings settings;
  settings.width = 120;
  settings.light = Eigen::Vector3f(-1, 0, 0.3f);  // from the left
  const Image shaded = render_scan(scan, {}, settings);
  const int mid = shaded.height / 2;
  EXPECT_GT(brightness(shaded, 30, mid), brightness(shaded, 90, mid) + 100);
  // No holes between the splats inside the silhouette.
  const auto background = pixel(shaded, 0, 0);
  for (int x = 20; x < 100; ++x) EXPECT_NE(pixel(shaded, x, mid), background) << x;
  scan.normals.clear();
  const Image flat = render_scan(scan, {}, settings);
  EXPECT_NE(pixel(flat, 60, mid), background);
}

TEST(SynthRender, MarkersAppearAtTheirPosition) {
  const Scan scan = sphere_scan();
  RenderMarker marker;
  marker.position = Eigen::Vector3f(25, 25, 30);  // upper right quadrant
  marker.color = {0, 0, 255};
  RenderSettings settings;
  settings.width = 216;
  const Image image = render_scan(scan, {marker}, settings);
  // The view spans the points' x/y box plus a 4% border either side of the larger side.
  Eigen::Vector2f lo = scan.points[0].head<2>(), hi = lo;
  for (const Eigen::Vector3f& p : scan.points) {
    lo = lo.cwiseMin(p.head<2>());
    hi = hi.cwiseMax(p.head<2>());
  }
  const double border = 0.04 * std::max(hi.x() - lo.x(), hi.y() - lo.y());
  const double scale = image.width / (hi.x() - lo.x() + 2 * border);
  const double top =
      hi.y() + border + 0.5 * (image.height / scale - (hi.y() - lo.y() + 2 * border));
  const int x = static_cast<int>((25 - (lo.x() - border)) * scale);
  const int y = static_cast<int>((top - 25) * scale);
  EXPECT_EQ(pixel(image, x, y), (std::array<std::uint8_t, 3>{0, 0, 255}));
  const auto outline = pixel(image, x + 6, y);  // radius 5 px, then a 1.5 px dark ring
  EXPECT_LT(outline[0] + outline[1] + outline[2], 100);
  EXPECT_NE(pixel(image, image.width - 1 - x, y), (std::array<std::uint8_t, 3>{0, 0, 255}));
}

TEST(SynthRender, PngHeaderAndSize) {
  Image image;
  image.width = 37;
  image.height = 21;
  image.rgb.assign(37 * 21 * 3, 128);
  const auto path = testing::temp_dir("") / "out.png";
  write_png(image, path);
  std::ifstream in(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_GT(bytes.size(), 8u + 25u + 12u);
  EXPECT_EQ(bytes.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  EXPECT_EQ(big_endian(bytes, 8), 13u);  // IHDR length
  EXPECT_EQ(bytes.substr(12, 4), "IHDR");
  EXPECT_EQ(big_endian(bytes, 16), 37u);
  EXPECT_EQ(big_endian(bytes, 20), 21u);
  EXPECT_EQ(bytes[24], 8);  // bit depth
  EXPECT_EQ(bytes[25], 2);  // colour type RGB
  EXPECT_EQ(bytes.substr(bytes.size() - 8, 4), "IEND");
}

TEST(SynthRender, Errors) {
  Image image;
  image.width = 2;
  image.height = 2;
  image.rgb.assign(12, 0);
  const auto missing = testing::temp_dir("") / "no_such_dir" / "out.png";
  expect_error([&] { write_png(image, missing); }, ErrorKind::kIo, missing.string());
  image.rgb.resize(5);
  expect_error([&] { write_png(image, testing::temp_dir("") / "x.png"); }, ErrorKind::kUsage,
               "2 x 2");
  RenderSettings settings;
  settings.width = 0;
  expect_error([&] { render_scan(sphere_scan(), {}, settings); }, ErrorKind::kUsage, "width");
}

}  // namespace
}  // namespace mpuface::synth
