// A gallery mesh in a static Embree 3 scene, with the two correspondence queries of the Embree
// baselines: the closest point on the mesh (rtcPointQuery) and the intersection of a
// probe normal's line with the mesh (rtcIntersect1, both ways). Exposed for the oracle tests and
// the benchmarks; make_embree_matcher() (matchers.hpp) wraps it in the shared ICP loop. The
// header keeps Embree out of its includes (the library links Embree privately).
#pragma once

#include <cstddef>
#include <memory>
#include <string>

#include <Eigen/Core>

#include "mpuface/scan.hpp"
#include "registration/icp.hpp"

namespace mpuface {

namespace synth {
class EmbreeDevice;  // embree/embree_scene.hpp: the process-wide RTCDevice and its error check
}  // namespace synth

// A triangle is kept unless its area is zero up to rounding: |e1 x e2| <= kDegenerateSine *
// |e1| |e2| (the sine of its angle at corner 0; zero-length edges included: a 1 mm sliver this
// thin is 1 nm wide, below the float vertices' resolution). Ericson's closest-point regions
// divide by the squared area, so such triangles are skipped; on a manifold mesh a zero-area
// triangle lies on its neighbours' edges, so no closest point is lost.
inline constexpr double kDegenerateSine = 1e-6;
bool degenerate_triangle(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                         const Eigen::Vector3d& c);

class EmbreeMesh {
 public:
  // Builds one static, robust (watertight) scene (RTC_BUILD_QUALITY_HIGH: built once per gallery
  // item in prepare(), queried every match) of mesh.triangles, degenerate ones skipped, on
  // `device` (null: the process-wide
  // synth::EmbreeDevice::shared()). The normal at a surface point is the barycentric
  // interpolation of mesh.normals (normalised) when there is one per point, else the face normal
  // (counter-clockwise, scan.hpp). Throws Error(kUsage) naming `context` for a triangle index out
  // of range, a non-finite vertex of a triangle or a normal count that is neither 0 nor one per
  // point; Error(kInternal) for an Embree error.
  EmbreeMesh(const Scan& mesh, const std::string& context,
             std::shared_ptr<synth::EmbreeDevice> device = nullptr);
  ~EmbreeMesh();
  EmbreeMesh(EmbreeMesh&&) noexcept;
  EmbreeMesh& operator=(EmbreeMesh&&) noexcept;
  EmbreeMesh(const EmbreeMesh&) = delete;
  EmbreeMesh& operator=(const EmbreeMesh&) = delete;

  std::size_t triangles() const;  // kept (non-degenerate) triangles

  // The closest point y on the mesh to p within `radius` mm (Ericson, Real-Time Collision
  // Detection 5.1.5, per triangle the BVH returns): target y, normal n at y, distance (p - y) . n
  // (signed, the point-to-plane residual). Invalid when no triangle lies within the radius.
  // Thread-safe (const, a point-query context per call).
  Correspondence closest(const Eigen::Vector3d& p, double radius) const;

  // The nearer intersection y = p + t d of the line through p along d (normalised here) with
  // the mesh, |t| <= radius, rays cast along +d and -d: the mesh analogue of Hu & Liu's
  // y = p - f(p) n (2013, Sect. 2.3, eq. 6). Normal n at y, distance (p - y) . n. Invalid when
  // neither ray hits or d is zero. Thread-safe.
  Correspondence ray(const Eigen::Vector3d& p, const Eigen::Vector3d& d, double radius) const;

  struct Data;  // embree_mesh_data.hpp

 private:
  std::unique_ptr<Data> data_;
};

}  // namespace mpuface
