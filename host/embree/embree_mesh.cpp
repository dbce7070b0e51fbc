// EmbreeMesh's build (embree_mesh.hpp): validation, degenerate triangles skipped, one static
// triangle geometry on shared buffers, RTC_BUILD_QUALITY_HIGH; and the surface point of a
// triangle both queries return.
#include <cmath>
#include <string>
#include <utility>

#include "embree/embree_mesh_data.hpp"
#include "mpuface/error.hpp"

namespace mpuface {

bool degenerate_triangle(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                         const Eigen::Vector3d& c) {
  const Eigen::Vector3d e1 = b - a, e2 = c - a;
  return !(e1.cross(e2).norm() > kDegenerateSine * e1.norm() * e2.norm());
}

Correspondence EmbreeMesh::Data::at(const Eigen::Vector3d& p, std::uint32_t triangle,
                                    const Eigen::Vector3d& w) const {
  const std::uint32_t* t = &indices[3 * static_cast<std::size_t>(triangle)];
  const std::array<Eigen::Vector3d, 3> v = corners(triangle);
  Correspondence c;
  c.target = w[0] * v[0] + w[1] * v[1] + w[2] * v[2];
  Eigen::Vector3d n = Eigen::Vector3d::Zero();
  if (!normals.empty()) {
    for (int k = 0; k < 3; ++k) n += w[k] * normals[t[k]].cast<double>();
  }
  // Vertex normals that cancel (a fold) say nothing: the face's own normal stands in.
  if (!(n.norm() > 1e-6)) n = (v[1] - v[0]).cross(v[2] - v[0]);
  c.normal = n.normalized();
  c.distance = (p - c.target).dot(c.normal);
  c.valid = std::isfinite(c.distance);
  return c;
}

EmbreeMesh::EmbreeMesh(const Scan& mesh, const std::string& context,
                       std::shared_ptr<synth::EmbreeDevice> device)
    : data_(std::make_unique<Data>()) {
  Data& d = *data_;
  d.device = device ? std::move(device) : synth::EmbreeDevice::shared();
  const std::size_t n = mesh.points.size();
  if (!mesh.normals.empty() && mesh.normals.size() != n) {
    throw Error(ErrorKind::kUsage, context + ": " + std::to_string(mesh.normals.size()) +
                                       " normals for " + std::to_string(n) +
                                       " points (the mesh needs one per point, or none)");
  }
  d.vertices.reserve(3 * n + 1);
  for (const Eigen::Vector3f& p : mesh.points)
    d.vertices.insert(d.vertices.end(), {p.x(), p.y(), p.z()});
  d.vertices.push_back(0.0f);  // padding for Embree's 16-byte load of the last vertex
  d.normals = mesh.normals;
  d.indices.reserve(3 * mesh.triangles.size());
  for (std::size_t i = 0; i < mesh.triangles.size(); ++i) {
    const Triangle& t = mesh.triangles[i];
    for (const std::uint32_t index : t) {
      if (index >= n) {
        throw Error(ErrorKind::kUsage, context + ": triangle " + std::to_string(i) +
                                           " references vertex " + std::to_string(index) + " of " +
                                           std::to_string(n));
      }
    }
    const Eigen::Vector3d a = d.vertex(t[0]), b = d.vertex(t[1]), c = d.vertex(t[2]);
    if (!a.allFinite() || !b.allFinite() || !c.allFinite()) {
      throw Error(ErrorKind::kUsage,
                  context + ": triangle " + std::to_string(i) + " has a non-finite vertex");
    }
    if (degenerate_triangle(a, b, c)) continue;  // zero area: skipped (embree_mesh.hpp)
    d.indices.insert(d.indices.end(), t.begin(), t.end());
  }
  if (d.indices.empty()) return;  // nothing to query: every query is invalid

  const RTCDevice dev = d.device->get();
  d.scene = rtcNewScene(dev);
  d.device->check(context.c_str());
  // Built once per gallery item (prepare) and queried ~100,000 times a match, so the best
  // builder (HIGH) rather than the scanner's Morton builder. Robust mode makes the ray test
  // watertight: without it, rays through a shared edge can miss both of its triangles (15 of 400
  // rays aimed at a tetrahedron's edges did in match_embree_oracle_test). Measured on a 24k
  // triangle face (BM_EmbreeSceneBuild, BM_EmbreeCorrespondence/embree_ray): it costs 13% a
  // ray pair (380 vs 336 ns) and builds in 14 instead of 106 ms.
  rtcSetSceneBuildQuality(d.scene, RTC_BUILD_QUALITY_HIGH);
  rtcSetSceneFlags(d.scene, RTC_SCENE_FLAG_ROBUST);
  // Released on every path out (the scene keeps its own reference once attached).
  const std::unique_ptr<RTCGeometryTy, void (*)(RTCGeometry)> geometry(
      rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_TRIANGLE), &rtcReleaseGeometry);
  d.device->check(context.c_str());
  rtcSetGeometryBuildQuality(geometry.get(), RTC_BUILD_QUALITY_HIGH);
  rtcSetSharedGeometryBuffer(geometry.get(), RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                             d.vertices.data(), 0, 3 * sizeof(float), n);
  rtcSetSharedGeometryBuffer(geometry.get(), RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                             d.indices.data(), 0, 3 * sizeof(std::uint32_t), d.triangle_count());
  rtcCommitGeometry(geometry.get());
  rtcAttachGeometry(d.scene, geometry.get());  // geometry ID 0
  d.device->check(context.c_str());
  rtcCommitScene(d.scene);
  d.device->check(context.c_str());
}

EmbreeMesh::~EmbreeMesh() = default;
EmbreeMesh::EmbreeMesh(EmbreeMesh&&) noexcept = default;
EmbreeMesh& EmbreeMesh::operator=(EmbreeMesh&&) noexcept = default;

std::size_t EmbreeMesh::triangles() const {
  return data_->triangle_count();
}

}  // namespace mpuface
