// The upper-face crop and rigid scan moves (host/face/crop.hpp).
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "face/crop.hpp"

namespace mpuface {
namespace {

using Eigen::Vector3f;

TEST(Crop, EachBound) {
  const CropSettings s;  // below 18, above 60, half width 55, depth 70, corner radius 25
  EXPECT_TRUE(in_upper_face(Vector3f(0, 0, 0), s));
  EXPECT_TRUE(in_upper_face(Vector3f(0, -17.9f, 0), s));
  EXPECT_FALSE(in_upper_face(Vector3f(0, -18.1f, 0), s));
  EXPECT_TRUE(in_upper_face(Vector3f(0, 59.9f, 0), s));
  EXPECT_FALSE(in_upper_face(Vector3f(0, 60.1f, 0), s));
  EXPECT_TRUE(in_upper_face(Vector3f(54.9f, 30, 0), s));
  EXPECT_TRUE(in_upper_face(Vector3f(-54.9f, 30, 0), s));
  EXPECT_FALSE(in_upper_face(Vector3f(55.1f, 30, 0), s));
  EXPECT_FALSE(in_upper_face(Vector3f(-55.1f, 30, 0), s));
  EXPECT_TRUE(in_upper_face(Vector3f(0, 0, -69.9f), s));
  EXPECT_FALSE(in_upper_face(Vector3f(0, 0, -70.1f), s));
  EXPECT_TRUE(in_upper_face(Vector3f(0, 0, 500), s));  // nothing in front is cut
  EXPECT_FALSE(in_upper_face(Vector3f(std::nanf(""), 0, 0), s));
}

TEST(Crop, RoundedLowerCorners) {
  const CropSettings s;
  // The arc's centre is (+-30, 7); the box corner (+-55, -18) is 35.4 mm from it.
  EXPECT_FALSE(in_upper_face(Vector3f(54, -17, 0), s));
  EXPECT_FALSE(in_upper_face(Vector3f(-54, -17, 0), s));
  const float d = 25.0f / std::numbers::sqrt2_v<float>;
  EXPECT_TRUE(in_upper_face(Vector3f(30 + d - 0.1f, 7 - d + 0.1f, 0), s));
  EXPECT_FALSE(in_upper_face(Vector3f(30 + d + 0.1f, 7 - d - 0.1f, 0), s));
  EXPECT_TRUE(in_upper_face(Vector3f(-30 - d + 0.1f, 7 - d + 0.1f, 0), s));
  // Straight edges on either side of the arc are untouched; the upper corners are square.
  EXPECT_TRUE(in_upper_face(Vector3f(29, -17.9f, 0), s));
  EXPECT_TRUE(in_upper_face(Vector3f(54.9f, 7.1f, 0), s));
  EXPECT_TRUE(in_upper_face(Vector3f(54.9f, 59.9f, 0), s));
  CropSettings square = s;
  square.corner_radius_mm = 0;
  EXPECT_TRUE(in_upper_face(Vector3f(54, -17, 0), square));
}

Scan strip() {
  // Four points along y at x = 0 with two triangles; point 1 lies below the crop.
  Scan scan;
  scan.points = {Vector3f(0, 0, 0), Vector3f(0, -40, 0), Vector3f(10, 10, 0), Vector3f(-10, 10, 0)};
  scan.normals = {Vector3f(0, 0, 1), Vector3f(0, 0, 1), Vector3f(1, 0, 0), Vector3f(0, 1, 0)};
  scan.colors = {{1, 2, 3}, {4, 5, 6}, {7, 8, 9}, {10, 11, 12}};
  scan.triangles = {{0, 1, 2}, {0, 2, 3}};
  return scan;
}

TEST(Crop, KeepsTrianglesOfKeptPointsReindexed) {
  const Scan out = crop_upper_face(strip(), Eigen::Isometry3d::Identity());
  ASSERT_EQ(out.points.size(), 3u);
  EXPECT_EQ(out.points[1], Vector3f(10, 10, 0));
  ASSERT_EQ(out.triangles.size(), 1u);
  EXPECT_EQ(out.triangles[0], (Triangle{0, 1, 2}));
  ASSERT_EQ(out.colors.size(), 3u);
  EXPECT_EQ(out.colors[1], (Rgb{7, 8, 9}));
  ASSERT_EQ(out.normals.size(), 3u);
}

TEST(Crop, MovesPointsAndRotatesNormals) {
  // The scan frame is the canonical frame turned 90 degrees about z and shifted.
  Eigen::Isometry3d to_canonical = Eigen::Isometry3d::Identity();
  to_canonical.linear() =
      Eigen::AngleAxisd(std::numbers::pi / 2, Eigen::Vector3d::UnitZ()).matrix();
  to_canonical.translation() = Eigen::Vector3d(0, 5, 0);
  Scan scan = strip();
  scan.colors.clear();
  const Scan out = crop_upper_face(scan, to_canonical);
  // (0,-40,0) -> (40, 5, 0): inside now; (10,10,0) -> (-10, 15, 0); (-10,10,0) -> (-10,-5,0).
  ASSERT_EQ(out.points.size(), 4u);
  EXPECT_LT((out.points[1] - Vector3f(40, 5, 0)).norm(), 1e-5f);
  EXPECT_LT((out.normals[2] - Vector3f(0, 1, 0)).norm(), 1e-6f);
  EXPECT_LT((out.normals[3] - Vector3f(-1, 0, 0)).norm(), 1e-6f);
  EXPECT_TRUE(out.colors.empty());
  EXPECT_EQ(out.triangles.size(), 2u);
}

TEST(Crop, EmptyScans) {
  const Scan empty;
  EXPECT_TRUE(crop_upper_face(empty, Eigen::Isometry3d::Identity()).empty());
  EXPECT_TRUE(transform_scan(empty, Eigen::Isometry3d::Identity()).empty());
  Eigen::Isometry3d far = Eigen::Isometry3d::Identity();
  far.translation() = Eigen::Vector3d(0, 0, -500);
  const Scan gone = crop_upper_face(strip(), far);
  EXPECT_TRUE(gone.empty());
  EXPECT_TRUE(gone.triangles.empty());
}

TEST(Crop, TransformScanMovesEverything) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitY()).matrix();
  t.translation() = Eigen::Vector3d(1, 2, 3);
  const Scan in = strip();
  const Scan out = transform_scan(in, t);
  ASSERT_EQ(out.points.size(), in.points.size());
  EXPECT_EQ(out.triangles, in.triangles);
  EXPECT_EQ(out.colors, in.colors);
  EXPECT_LT((out.points[2] - Vector3f(-9, 12, 3)).norm(), 1e-5f);
  EXPECT_LT((out.normals[0] - Vector3f(0, 0, -1)).norm(), 1e-6f);
  EXPECT_LT((out.normals[2] - Vector3f(-1, 0, 0)).norm(), 1e-6f);
}

}  // namespace
}  // namespace mpuface
