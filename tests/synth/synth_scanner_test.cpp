// Virtual range scanner: exact hits on a sphere, perspective mode, tags, and the range mesh.
#include <cmath>
#include <limits>
#include <optional>

#include <gtest/gtest.h>
#include <omp.h>

#include "synth/scanner.hpp"
#include "synth_test_meshes.hpp"
#include "test_util.hpp"

namespace mpuface::synth {
namespace {

using mpuface::testing::expect_error;
using mpuface::testing::icosphere;
using mpuface::testing::plane;

constexpr float kScannerSphereRadius = 50.0f;

// Closest hit in double over every triangle (Moller-Trumbore): the triangle index.
std::optional<std::size_t> reference_hit(const SceneMesh& mesh, const Eigen::Vector3d& o,
                                         const Eigen::Vector3d& d) {
  double best = std::numeric_limits<double>::infinity();
  std::optional<std::size_t> found;
  for (std::size_t i = 0; i < mesh.triangles.size(); ++i) {
    const Eigen::Vector3d a = mesh.vertices[mesh.triangles[i][0]].cast<double>();
    const Eigen::Vector3d e1 = mesh.vertices[mesh.triangles[i][1]].cast<double>() - a;
    const Eigen::Vector3d e2 = mesh.vertices[mesh.triangles[i][2]].cast<double>() - a;
    const Eigen::Vector3d p = d.cross(e2);
    const double det = e1.dot(p);
    if (std::abs(det) < 1e-12) continue;
    const Eigen::Vector3d s = o - a;
    const double u = s.dot(p) / det;
    const Eigen::Vector3d q = s.cross(e1);
    const double v = d.dot(q) / det;
    const double t = e2.dot(q) / det;
    if (u < -1e-9 || v < -1e-9 || u + v > 1 + 1e-9 || t <= 0 || t >= best) continue;
    best = t;
    found = i;
  }
  return found;
}

double plane_distance(const SceneMesh& mesh, std::size_t tri, const Eigen::Vector3f& point) {
  const Eigen::Vector3d a = mesh.vertices[mesh.triangles[tri][0]].cast<double>();
  const Eigen::Vector3d n = (mesh.vertices[mesh.triangles[tri][1]].cast<double>() - a)
                                .cross(mesh.vertices[mesh.triangles[tri][2]].cast<double>() - a)
                                .normalized();
  return std::abs(n.dot(point.cast<double>() - a));
}

// How far the tessellation lies inside the sphere at most.
double sagitta(const SceneMesh& mesh) {
  const double e = mpuface::testing::max_edge(mesh);
  return kScannerSphereRadius -
         std::sqrt(kScannerSphereRadius * kScannerSphereRadius - e * e / 3.0 * 1.2);
}

TEST(SynthScanner, OrthographicSphereIsExact) {
  const SceneMesh mesh = icosphere(kScannerSphereRadius, 5);
  const RangeImage image = cast_range_image(mesh, CameraSettings{});
  float lo = 0, hi = 0;
  for (const Eigen::Vector3f& v : mesh.vertices) lo = std::min(lo, v.x()), hi = std::max(hi, v.x());
  const double pitch = CameraSettings{}.pitch_mm;
  EXPECT_EQ(image.width, static_cast<int>(std::floor((hi - lo + 4.0) / pitch)) + 1);
  const double inside = sagitta(mesh);
  ASSERT_LT(inside, 0.05);
  int valid = 0, checked = 0;
  for (int i = 0; i < image.width * image.height; ++i) {
    const Eigen::Vector3f o = image.origin[i];
    EXPECT_FLOAT_EQ(image.direction[i].z(), -1.0f);
    const double r_xy = o.head<2>().norm();
    if (r_xy < kScannerSphereRadius - 1.0) {
      ASSERT_TRUE(image.valid[i]) << i;
    }
    if (r_xy > kScannerSphereRadius + 0.1) {
      ASSERT_FALSE(image.valid[i]) << i;
    }
    if (!image.valid[i]) continue;
    ++valid;
    const Eigen::Vector3f p = image.point(i);
    ASSERT_GT(p.z(), -1e-3f) << "hit the far side";
    EXPECT_LE(p.norm(), kScannerSphereRadius + 1e-4);
    EXPECT_GE(p.norm(), kScannerSphereRadius - inside - 1e-4);
    EXPECT_NEAR(image.normal[i].norm(), 1.0f, 1e-5f);
    EXPECT_LT(image.normal[i].dot(image.direction[i]), 0.0f);
    EXPECT_EQ(image.surface[i], Surface::kSkin);
    if (i % 5 != 0) continue;
    const auto tri = reference_hit(mesh, o.cast<double>(), image.direction[i].cast<double>());
    ASSERT_TRUE(tri.has_value()) << i;
    EXPECT_LT(plane_distance(mesh, *tri, p), 1e-4) << i;
    ++checked;
  }
  EXPECT_NEAR(valid * 0.8 * 0.8, M_PI * kScannerSphereRadius * kScannerSphereRadius,
              0.02 * M_PI * kScannerSphereRadius * kScannerSphereRadius);
  EXPECT_GT(checked, 1000);
}

TEST(SynthScanner, OrthographicGridLayout) {
  const SceneMesh mesh = plane(-10, 10, -5, 5, 10);
  CameraSettings camera;
  camera.pitch_mm = 0.5f;
  camera.margin_mm = 1.0f;
  const RangeImage image = cast_range_image(mesh, camera);
  EXPECT_EQ(image.width, 45);
  EXPECT_EQ(image.height, 25);
  EXPECT_FLOAT_EQ(image.origin[0].x(), -11.0f);  // column 0 at -x
  EXPECT_FLOAT_EQ(image.origin[0].y(), 6.0f);    // row 0 at +y
  EXPECT_FLOAT_EQ(image.origin[0].z(), 10.0f);
  EXPECT_FLOAT_EQ(image.origin[image.width + 1].x(), -10.5f);
  EXPECT_FLOAT_EQ(image.origin[image.width + 1].y(), 5.5f);
  EXPECT_FALSE(image.valid[0]);
  EXPECT_TRUE(image.valid[12 * 45 + 22]);
  EXPECT_FLOAT_EQ(image.depth[12 * 45 + 22], 10.0f);
}

TEST(SynthScanner, PerspectiveHitsSphere) {
  const SceneMesh mesh = icosphere(kScannerSphereRadius, 5);
  CameraSettings camera;
  camera.perspective = true;
  camera.position = Eigen::Vector3f(0, 0, 400);
  const RangeImage image = cast_range_image(mesh, camera);
  ASSERT_EQ(image.width, 320);
  ASSERT_EQ(image.height, 240);
  const double inside = sagitta(mesh);
  int valid = 0;
  for (int i = 0; i < image.width * image.height; ++i) {
    EXPECT_NEAR(image.direction[i].norm(), 1.0f, 1e-6f);
    if (!image.valid[i]) continue;
    ++valid;
    const Eigen::Vector3f p = image.point(i);
    EXPECT_LE(p.norm(), kScannerSphereRadius + 1e-4);
    EXPECT_GE(p.norm(), kScannerSphereRadius - inside - 1e-4);
    EXPECT_GT(p.z(), 0.0f);
  }
  // The silhouette's angular radius: asin(R / 400).
  const double rpx = 575.8 * std::tan(std::asin(kScannerSphereRadius / 400.0));
  EXPECT_NEAR(valid, M_PI * rpx * rpx, 0.03 * M_PI * rpx * rpx);
  // Pixel (u, v) looks along ((u - cx) / fx, -(v - cy) / fy, -1): up is row 0.
  const int top = 20 * image.width + 160, centre = 120 * image.width + 160;
  EXPECT_GT(image.direction[top].y(), 0.0f);
  ASSERT_TRUE(image.valid[centre]);
  EXPECT_NEAR(image.depth[centre], 350.0f, 0.05f);
}

TEST(SynthScanner, SurfaceTags) {
  SceneMesh mesh = icosphere(kScannerSphereRadius, 4);
  for (const Triangle& t : mesh.triangles) {
    const float x = (mesh.vertices[t[0]] + mesh.vertices[t[1]] + mesh.vertices[t[2]]).x();
    mesh.surface.push_back(x > 0 ? Surface::kEye : Surface::kSkin);
  }
  const RangeImage image = cast_range_image(mesh, CameraSettings{});
  for (int i = 0; i < image.width * image.height; ++i) {
    if (!image.valid[i]) continue;
    if (image.point(i).x() > 5) {
      EXPECT_EQ(image.surface[i], Surface::kEye);
    }
    if (image.point(i).x() < -5) {
      EXPECT_EQ(image.surface[i], Surface::kSkin);
    }
  }
}

TEST(SynthScanner, SameForAnyThreadCount) {
  const SceneMesh mesh = icosphere(kScannerSphereRadius, 4);
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  const RangeImage one = cast_range_image(mesh, CameraSettings{});
  omp_set_num_threads(2);
  const RangeImage two = cast_range_image(mesh, CameraSettings{});
  omp_set_num_threads(threads);
  EXPECT_EQ(one.valid, two.valid);
  EXPECT_EQ(one.depth, two.depth);
  EXPECT_EQ(one.normal, two.normal);
}

TEST(SynthScanner, RejectsBadInput) {
  SceneMesh mesh = plane(0, 10, 0, 10, 5);
  CameraSettings camera;
  camera.pitch_mm = 0;
  expect_error([&] { cast_range_image(mesh, camera); }, ErrorKind::kUsage, "pitch");
  expect_error([&] { cast_range_image(SceneMesh{}, CameraSettings{}); }, ErrorKind::kUsage,
               "empty mesh");
  mesh.surface.assign(3, Surface::kSkin);
  expect_error([&] { cast_range_image(mesh, CameraSettings{}); }, ErrorKind::kInternal,
               "surface tags");
  mesh.surface.clear();
  mesh.triangles.push_back({0, 1, 99});
  expect_error([&] { cast_range_image(mesh, CameraSettings{}); }, ErrorKind::kInternal,
               "references vertex 99");
}

TEST(SynthRangeMesh, SphereWindingEdgesAndNormals) {
  const RangeImage image = cast_range_image(icosphere(kScannerSphereRadius, 5), CameraSettings{});
  std::vector<std::int32_t> pixel_to_point;
  const float max_edge = 2.0f;
  const Scan scan = range_image_to_scan(image, max_edge, pixel_to_point);
  validate_scan(scan, "range mesh");
  ASSERT_EQ(pixel_to_point.size(), image.valid.size());
  int valid = 0;
  for (std::size_t i = 0; i < image.valid.size(); ++i) {
    if (!image.valid[i]) {
      EXPECT_EQ(pixel_to_point[i], -1);
      continue;
    }
    ASSERT_EQ(pixel_to_point[i], valid);
    EXPECT_EQ(scan.points[valid], image.point(static_cast<int>(i)));
    ++valid;
  }
  ASSERT_EQ(scan.points.size(), static_cast<std::size_t>(valid));
  ASSERT_EQ(scan.normals.size(), scan.points.size());
  EXPECT_GT(scan.triangles.size(), 1.6 * valid);  // fewer at the steep rim
  for (const Triangle& t : scan.triangles) {
    const Eigen::Vector3f& a = scan.points[t[0]];
    const Eigen::Vector3f& b = scan.points[t[1]];
    const Eigen::Vector3f& c = scan.points[t[2]];
    EXPECT_GT((b - a).cross(c - a).z(), 0.0f);
    EXPECT_LE((b - a).norm(), max_edge);
    EXPECT_LE((c - b).norm(), max_edge);
    EXPECT_LE((a - c).norm(), max_edge);
  }
  for (std::size_t i = 0; i < scan.points.size(); ++i) {
    EXPECT_NEAR(scan.normals[i].norm(), 1.0f, 1e-5f);
    EXPECT_GE(scan.normals[i].z(), 0.0f);
    if (scan.points[i].z() > 10) {
      EXPECT_GT(scan.normals[i].dot(scan.points[i].normalized()), 0.99f);
    }
  }
}

TEST(SynthRangeMesh, FlatPlaneAndDepthStep) {
  SceneMesh mesh = plane(-20, 0, -10, 10, 20);
  const SceneMesh upper = plane(0, 20, -10, 10, 20, 5.0f);  // a 5 mm step at x = 0
  const auto base = static_cast<std::uint32_t>(mesh.vertices.size());
  mesh.vertices.insert(mesh.vertices.end(), upper.vertices.begin(), upper.vertices.end());
  for (Triangle t : upper.triangles)
    mesh.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
  CameraSettings camera;
  camera.pitch_mm = 1.0f;
  camera.margin_mm = 0.5f;  // rays at x, y = +-19.5, ..., +-0.5: none on an edge of the mesh
  const RangeImage image = cast_range_image(mesh, camera);
  const Scan scan = range_image_to_scan(image, 2.0f);
  ASSERT_EQ(scan.points.size(), 40u * 20u);
  // 19 row pairs of 39 cells, one of which spans the step and stays open.
  EXPECT_EQ(scan.triangles.size(), 19u * 38u * 2u);
  for (const Eigen::Vector3f& n : scan.normals) {
    EXPECT_NEAR(n.x(), 0.0f, 1e-6f);
    EXPECT_NEAR(n.y(), 0.0f, 1e-6f);
    EXPECT_NEAR(n.z(), 1.0f, 1e-6f);
  }
  for (const Triangle& t : scan.triangles) {
    const float z0 = scan.points[t[0]].z();
    EXPECT_EQ(scan.points[t[1]].z(), z0);
    EXPECT_EQ(scan.points[t[2]].z(), z0);
  }
}

}  // namespace
}  // namespace mpuface::synth
