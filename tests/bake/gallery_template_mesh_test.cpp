#include "bake/template_mesh.hpp"

#include <Eigen/Geometry>

#include "gallery_bake_shapes.hpp"
#include "test_util.hpp"

namespace mpuface {
namespace {

using namespace mpuface::testing;

TEST(TemplateMesh, SphereZeroSetIsAClosedOutwardMesh) {
  const TemplateGrid& grid = sphere_grid();
  const Scan mesh = template_mesh(grid);
  ASSERT_GT(mesh.points.size(), 10000u);
  ASSERT_GT(mesh.triangles.size(), mesh.points.size());
  validate_scan(mesh, "sphere mesh");
  double max_err = 0;
  for (const Eigen::Vector3f& p : mesh.points)
    max_err = std::max(max_err, std::abs(p.norm() - 50.0));
  EXPECT_LT(max_err, 0.1);
  int outward = 0;
  for (const Triangle& t : mesh.triangles) {
    const Eigen::Vector3f a = mesh.points[t[0]], b = mesh.points[t[1]], c = mesh.points[t[2]];
    const Eigen::Vector3f n = (b - a).cross(c - a);
    outward += n.dot(a + b + c) > 0 ? 1 : 0;
    EXPECT_GT(mesh.normals[t[0]].dot(a.normalized()), 0.99f);
  }
  EXPECT_EQ(outward, static_cast<int>(mesh.triangles.size()));
}

TEST(TemplateMesh, EmptyGridGivesEmptyMesh) {
  TemplateGrid grid;
  EXPECT_TRUE(template_mesh(grid).points.empty());
}

}  // namespace
}  // namespace mpuface
