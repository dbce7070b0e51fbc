// The deviation colormap of `mpuface match --out-aligned` (host/match/deviation_colors.hpp):
// the stops, interpolation, clamping and the rejected grey; then deviations and colours of points
// at known distances from a baked sphere, moved by a known pose.
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "eval/deviation_colors.hpp"
#include "gallery_bake_shapes.hpp"

namespace mpuface {
namespace {

TEST(MatchDeviationColors, StopsInterpolationAndClamping) {
  EXPECT_EQ(deviation_color(0, 2), (Rgb{247, 247, 247}));   // on the surface: white
  EXPECT_EQ(deviation_color(-2, 2), (Rgb{5, 113, 176}));    // behind: dark blue
  EXPECT_EQ(deviation_color(2, 2), (Rgb{202, 0, 32}));      // in front: dark red
  EXPECT_EQ(deviation_color(-1, 2), (Rgb{146, 197, 222}));  // the inner stops
  EXPECT_EQ(deviation_color(1, 2), (Rgb{244, 165, 130}));
  EXPECT_EQ(deviation_color(50, 2), deviation_color(2, 2));  // clamped
  EXPECT_EQ(deviation_color(-50, 2), deviation_color(-2, 2));
  // Halfway between the white and the first red stop, rounded.
  EXPECT_EQ(deviation_color(0.5, 2), (Rgb{246, 206, 189}));
  // The range scales the map.
  EXPECT_EQ(deviation_color(-5, 10), deviation_color(-1, 2));
}

TEST(MatchDeviationColors, SidesAreBlueAndRedAndRejectedIsGrey) {
  for (double d = 0.1; d <= 3.0; d += 0.1) {
    const Rgb front = deviation_color(d, 2), back = deviation_color(-d, 2);
    EXPECT_GT(front[0], front[2]) << d;  // red dominates in front
    EXPECT_GT(back[2], back[0]) << d;    // blue behind
    EXPECT_NE(front, kRejectedColor);
    EXPECT_NE(back, kRejectedColor);
  }
  EXPECT_EQ(deviation_color(std::numeric_limits<double>::quiet_NaN(), 2), kRejectedColor);
  EXPECT_EQ(deviation_color(std::numeric_limits<double>::infinity(), 2), kRejectedColor);
  EXPECT_EQ(deviation_color(0, 0), kRejectedColor);  // no range: nothing to map
  EXPECT_EQ(deviation_color(0, -1), kRejectedColor);
}

// Points at radius 50 + d on the baked R = 50 sphere, given in a frame moved by `pose`.
TEST(MatchDeviationColors, DeviationsFromTheTemplateAfterThePose) {
  const TemplateGrid& grid = testing::sphere_grid();
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d(0, 1, 1).normalized()).toRotationMatrix();
  pose.translation() = Eigen::Vector3d(4, -3, 7);
  const std::vector<double> offsets{0.0, 1.5, -1.5, 1.9, 3.0, -3.5, 40.0};
  const Eigen::Vector3d dir = Eigen::Vector3d(1, 2, 2).normalized();
  Scan probe;
  for (const double d : offsets) {
    probe.points.push_back((pose.inverse() * ((50 + d) * dir)).cast<float>());
    probe.normals.push_back((pose.linear().transpose() * dir).cast<float>());
  }
  const double tolerance = 2.0;
  const std::vector<PointDeviation> dev = probe_deviations(probe, pose, grid, tolerance);
  ASSERT_EQ(dev.size(), offsets.size());
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_TRUE(dev[i].inlier) << offsets[i];
    EXPECT_NEAR(dev[i].signed_mm, offsets[i], 0.05) << offsets[i];
  }
  for (std::size_t i = 4; i < offsets.size(); ++i) EXPECT_FALSE(dev[i].inlier) << offsets[i];

  const Scan coloured = colour_by_deviation(probe, pose, grid, tolerance);
  ASSERT_EQ(coloured.colors.size(), offsets.size());
  ASSERT_EQ(coloured.normals.size(), offsets.size());
  for (std::size_t i = 0; i < offsets.size(); ++i) {
    EXPECT_NEAR((coloured.points[i].cast<double>() - (50 + offsets[i]) * dir).norm(), 0, 1e-4);
    EXPECT_NEAR((coloured.normals[i].cast<double>() - dir).norm(), 0, 1e-5);
  }
  EXPECT_EQ(coloured.colors[1], deviation_color(dev[1].signed_mm, tolerance));
  EXPECT_GT(coloured.colors[1][0], coloured.colors[1][2]);  // +1.5 mm: red
  EXPECT_GT(coloured.colors[2][2], coloured.colors[2][0]);  // -1.5 mm: blue
  EXPECT_GT(coloured.colors[0][1], 240);                    // on the surface: white
  for (std::size_t i = 4; i < offsets.size(); ++i) EXPECT_EQ(coloured.colors[i], kRejectedColor);
}

TEST(MatchDeviationColors, EmptyProbe) {
  const Scan empty;
  EXPECT_TRUE(
      probe_deviations(empty, Eigen::Isometry3d::Identity(), testing::sphere_grid(), 2).empty());
  const Scan c =
      colour_by_deviation(empty, Eigen::Isometry3d::Identity(), testing::sphere_grid(), 2);
  EXPECT_TRUE(c.empty());
  EXPECT_TRUE(c.colors.empty());
}

}  // namespace
}  // namespace mpuface
