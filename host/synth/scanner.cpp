// cast_range_image: Embree ray casting of a SceneMesh into a RangeImage, hits refined in double.
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "embree/embree_scene.hpp"
#include "mpuface/error.hpp"
#include "synth/scanner.hpp"

namespace mpuface::synth {

namespace {

constexpr double kMaxPixels = 1 << 28;

void check_size(double width, double height) {
  if (!(width >= 1 && height >= 1 && width * height <= kMaxPixels)) {
    throw Error(ErrorKind::kUsage, "cast_range_image: image of " + std::to_string(width) + " x " +
                                       std::to_string(height) + " pixels is out of range");
  }
}

// A grid at pitch_mm over the mesh's x/y box plus the margin, from 10 mm above its top, along -z.
void orthographic_rays(const SceneMesh& mesh, const CameraSettings& camera, RangeImage& image) {
  if (mesh.vertices.empty()) throw Error(ErrorKind::kUsage, "cast_range_image: empty mesh");
  if (!(camera.pitch_mm > 0) || !(camera.margin_mm >= 0)) {
    throw Error(ErrorKind::kUsage, "cast_range_image: pitch must be > 0 and margin >= 0");
  }
  Eigen::Vector3f lo = mesh.vertices.front(), hi = lo;
  for (const Eigen::Vector3f& v : mesh.vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  const double pitch = camera.pitch_mm, margin = camera.margin_mm;
  const double width = std::floor((hi.x() - lo.x() + 2.0 * margin) / pitch) + 1;
  const double height = std::floor((hi.y() - lo.y() + 2.0 * margin) / pitch) + 1;
  check_size(width, height);
  image.width = static_cast<int>(width);
  image.height = static_cast<int>(height);
  const double x0 = lo.x() - margin, y0 = hi.y() + margin;
  const float z = hi.z() + 10.0f;
  image.origin.resize(static_cast<std::size_t>(image.width) * image.height);
  image.direction.assign(image.origin.size(), Eigen::Vector3f(0, 0, -1));
  for (int r = 0; r < image.height; ++r) {
    for (int c = 0; c < image.width; ++c) {
      image.origin[static_cast<std::size_t>(r) * image.width + c] = Eigen::Vector3f(
          static_cast<float>(x0 + c * pitch), static_cast<float>(y0 - r * pitch), z);
    }
  }
}

// A pinhole at camera.position looking along -z: pixel (u, v) looks along
// ((u - cx) / fx, -(v - cy) / fy, -1).
void perspective_rays(const CameraSettings& camera, RangeImage& image) {
  if (!(camera.fx > 0 && camera.fy > 0)) {
    throw Error(ErrorKind::kUsage, "cast_range_image: focal lengths must be positive");
  }
  check_size(camera.width, camera.height);
  image.width = camera.width;
  image.height = camera.height;
  image.origin.assign(static_cast<std::size_t>(image.width) * image.height, camera.position);
  image.direction.resize(image.origin.size());
  for (int r = 0; r < image.height; ++r) {
    for (int c = 0; c < image.width; ++c) {
      const Eigen::Vector3d d((c - camera.cx) / camera.fx, -(r - camera.cy) / camera.fy, -1.0);
      image.direction[static_cast<std::size_t>(r) * image.width + c] = d.normalized().cast<float>();
    }
  }
}

}  // namespace

RangeImage cast_range_image(const SceneMesh& mesh, const CameraSettings& camera) {
  if (!mesh.surface.empty() && mesh.surface.size() != mesh.triangles.size()) {
    throw Error(ErrorKind::kInternal, "cast_range_image: " + std::to_string(mesh.surface.size()) +
                                          " surface tags for " +
                                          std::to_string(mesh.triangles.size()) + " triangles");
  }
  RangeImage image;
  if (camera.perspective) {
    perspective_rays(camera, image);
  } else {
    orthographic_rays(mesh, camera, image);
  }
  const EmbreeScene scene(mesh.vertices, mesh.triangles, "cast_range_image");
  const std::size_t n = image.origin.size();
  image.depth.assign(n, 0.0f);
  image.valid.assign(n, 0);
  image.normal.assign(n, Eigen::Vector3f::Zero());
  image.surface.assign(n, Surface::kSkin);
  const int width = image.width;

#pragma omp parallel
  {
    std::vector<RayHit> hits(static_cast<std::size_t>(width));
#pragma omp for schedule(dynamic, 4)
    for (int r = 0; r < image.height; ++r) {
      const std::size_t row = static_cast<std::size_t>(r) * width;
      scene.intersect({image.origin.data() + row, hits.size()},
                      {image.direction.data() + row, hits.size()}, hits);
      for (int c = 0; c < width; ++c) {
        const RayHit& hit = hits[static_cast<std::size_t>(c)];
        if (!hit.hit()) continue;
        const std::size_t i = row + c;
        // Embree's float hit is off by up to ~1e-5 mm on a face; re-intersecting the hit
        // triangle's plane in double leaves only the rounding of the stored depth.
        const Triangle& tri = mesh.triangles[hit.triangle];
        const Eigen::Vector3d a = mesh.vertices[tri[0]].cast<double>();
        const Eigen::Vector3d b = mesh.vertices[tri[1]].cast<double>();
        const Eigen::Vector3d e = mesh.vertices[tri[2]].cast<double>();
        const Eigen::Vector3d o = image.origin[i].cast<double>();
        const Eigen::Vector3d d = image.direction[i].cast<double>();
        Eigen::Vector3d normal = (b - a).cross(e - a);
        const double denom = normal.dot(d);
        const double t = denom != 0.0 ? normal.dot(a - o) / denom : hit.t;
        const double length = normal.norm();
        if (!(length > 0) || !std::isfinite(t)) continue;  // degenerate triangle
        normal /= length;
        if (denom > 0) normal = -normal;
        image.depth[i] = static_cast<float>(t);
        image.normal[i] = normal.cast<float>();
        image.valid[i] = 1;
        image.surface[i] = mesh.surface.empty() ? Surface::kSkin : mesh.surface[hit.triangle];
      }
    }
  }
  return image;
}

}  // namespace mpuface::synth
