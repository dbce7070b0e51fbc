// Meshes built in code for the scanner, artefact and render tests.
#pragma once

#include <cmath>
#include <cstdint>
#include <map>
#include <utility>

#include <Eigen/Geometry>

#include "synth/face_model.hpp"
#include "synth/scanner.hpp"

namespace mpuface::testing {

// An icosphere of `radius` mm around `centre`, `level` times subdivided, counter-clockwise
// seen from outside.
inline synth::SceneMesh icosphere(float radius, int level,
                                  const Eigen::Vector3f& centre = Eigen::Vector3f::Zero()) {
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<Eigen::Vector3d> v = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0},
                                    {0, -1, t}, {0, 1, t}, {0, -1, -t}, {0, 1, -t},
                                    {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  std::vector<Triangle> f = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                             {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                             {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                             {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (auto& p : v) p.normalize();
  for (int l = 0; l < level; ++l) {
    std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> mid;
    const auto middle = [&](std::uint32_t a, std::uint32_t b) {
      const auto key = std::minmax(a, b);
      const auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      v.push_back((v[a] + v[b]).normalized());
      return mid[key] = static_cast<std::uint32_t>(v.size() - 1);
    };
    std::vector<Triangle> next;
    for (const Triangle& tri : f) {
      const std::uint32_t ab = middle(tri[0], tri[1]), bc = middle(tri[1], tri[2]);
      const std::uint32_t ca = middle(tri[2], tri[0]);
      next.push_back({tri[0], ab, ca});
      next.push_back({tri[1], bc, ab});
      next.push_back({tri[2], ca, bc});
      next.push_back({ab, bc, ca});
    }
    f = std::move(next);
  }
  synth::SceneMesh mesh;
  for (const auto& p : v) mesh.vertices.push_back(centre + (radius * p).cast<float>());
  mesh.triangles = std::move(f);
  return mesh;
}

// A flat grid at height z over [x0, x1] x [y0, y1] with `step` mm cells, facing +z.
inline synth::SceneMesh plane(float x0, float x1, float y0, float y1, float step, float z = 0) {
  synth::SceneMesh mesh;
  const int nx = static_cast<int>(std::lround((x1 - x0) / step)) + 1;
  const int ny = static_cast<int>(std::lround((y1 - y0) / step)) + 1;
  for (int r = 0; r < ny; ++r) {
    for (int c = 0; c < nx; ++c) mesh.vertices.emplace_back(x0 + c * step, y0 + r * step, z);
  }
  for (int r = 0; r + 1 < ny; ++r) {
    for (int c = 0; c + 1 < nx; ++c) {
      const auto i = static_cast<std::uint32_t>(r * nx + c), n = static_cast<std::uint32_t>(nx);
      mesh.triangles.push_back({i, i + 1, i + n + 1});
      mesh.triangles.push_back({i, i + n + 1, i + n});
    }
  }
  return mesh;
}

inline double max_edge(const synth::SceneMesh& mesh) {
  double longest = 0;
  for (const Triangle& t : mesh.triangles) {
    for (int k = 0; k < 3; ++k) {
      longest =
          std::max<double>(longest, (mesh.vertices[t[k]] - mesh.vertices[t[(k + 1) % 3]]).norm());
    }
  }
  return longest;
}

// The mean shape's vertex i, and the vertex of the mean shape that stands out most along +z.
inline Eigen::Vector3f vertex(const synth::FaceModel& m, std::uint32_t i) {
  return Eigen::Vector3f(m.mean[3 * i], m.mean[3 * i + 1], m.mean[3 * i + 2]);
}
inline std::uint32_t highest_vertex(const synth::FaceModel& m) {
  std::uint32_t best = 0;
  for (std::uint32_t i = 0; i < m.vertex_count; ++i)
    if (m.mean[3 * i + 2] > m.mean[3 * best + 2]) best = i;
  return best;
}

}  // namespace mpuface::testing
