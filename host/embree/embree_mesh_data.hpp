// The inside of EmbreeMesh (embree_mesh.hpp), shared by its build (embree_mesh.cpp) and its two
// queries (embree_closest.cpp, embree_ray.cpp). Not part of the library's interface: it pulls in
// Embree, which the library links privately.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include <embree3/rtcore.h>
#include <Eigen/Core>

#include "embree/embree_mesh.hpp"
#include "embree/embree_scene.hpp"

namespace mpuface {

struct EmbreeMesh::Data {
  std::shared_ptr<synth::EmbreeDevice> device;  // outlives the scene
  RTCScene scene = nullptr;                     // committed, static; null when no triangle kept
  // The vertex and index arrays, shared with Embree (rtcSetSharedGeometryBuffer) and read by the
  // point-query callback directly: Embree's getters must not be called inside a callback (Embree
  // issue #515), so the callback gets this struct as its user data instead.
  std::vector<float> vertices;           // x, y, z per vertex, then one float of padding (Embree
                                         // reads the last vertex with a 16-byte load)
  std::vector<std::uint32_t> indices;    // 3 per kept triangle, in the scan's triangle order
  std::vector<Eigen::Vector3f> normals;  // one per vertex, or empty: face normals

  Data() = default;
  Data(const Data&) = delete;
  Data& operator=(const Data&) = delete;
  ~Data() {
    if (scene != nullptr) rtcReleaseScene(scene);
  }

  std::size_t triangle_count() const { return indices.size() / 3; }

  Eigen::Vector3d vertex(std::uint32_t i) const {
    const float* v = &vertices[3 * static_cast<std::size_t>(i)];
    return {v[0], v[1], v[2]};
  }

  std::array<Eigen::Vector3d, 3> corners(std::uint32_t triangle) const {
    const std::uint32_t* t = &indices[3 * static_cast<std::size_t>(triangle)];
    return {vertex(t[0]), vertex(t[1]), vertex(t[2])};
  }

  // The correspondence at the point of `triangle` with barycentric weights w (w0 + w1 + w2 = 1):
  // y = sum w_i v_i, n = the normalised interpolated vertex normal (the face normal without
  // vertex normals, or where they cancel), distance (p - y) . n.
  Correspondence at(const Eigen::Vector3d& p, std::uint32_t triangle,
                    const Eigen::Vector3d& w) const;
};

}  // namespace mpuface
