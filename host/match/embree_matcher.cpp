// The Embree baselines: ICP on the registered gallery mesh, with correspondences from
// an Embree BVH per gallery item (EmbreeMesh, embree_mesh.hpp):
//   "embree-closest": y = the closest point on the mesh to p (rtcPointQuery);
//   "embree-ray":     y = the nearer intersection of the line p + t n (n: the probe normal after
//                     the pose) with the mesh, the mesh analogue of Hu & Liu's y = p - f(p) n
//                     (2013, Sect. 2.3, eq. 6).
// Both use the mesh normal n_y at y (interpolated vertex normals) for the point-to-plane term,
// with distance (p - y) . n_y; IcpSettings::normal does not apply. Trimming (Ben Amor et al.,
// ICPR 2006, Sect. 3), the schedule, the solve, stopping and the statistics (Sect. 4) are the
// shared loop's (run_icp), exactly as for the kd-tree baseline.
//
// Search radius: a correspondence step does not know the current tolerance T_k, so both queries
// search within the largest tolerance of the schedule, max(tolerance_start_mm, tolerance_end_mm):
// every correspondence the loop could accept has |(p - y) . n_y| <= |p - y| <= that radius in
// the interior of the mesh, so nothing acceptable is lost there; beyond it the step is invalid.
// (Unlike the kd-tree, a point whose closest point is farther than the radius, seen at a grazing
// angle over the mesh's border, is rejected rather than kept with a small plane residual.)
//
// Threads: run_icp calls the step from OpenMP threads. Committed Embree scenes are safe to query
// concurrently and each query makes its own context, so the step is const and lock-free. One
// RTCDevice (the process-wide synth::EmbreeDevice) serves every scene.
#include <algorithm>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "embree/embree_mesh.hpp"
#include "embree/embree_scene.hpp"
#include "match/matchers.hpp"
#include "mpuface/error.hpp"

namespace mpuface {
namespace {

class EmbreeMatcher final : public Matcher {
 public:
  explicit EmbreeMatcher(bool ray) : ray_(ray), device_(synth::EmbreeDevice::shared()) {}

  std::string name() const override { return ray_ ? "embree-ray" : "embree-closest"; }

  void prepare(const std::vector<GalleryItem>& gallery) override {
    std::vector<EmbreeMesh> meshes;
    meshes.reserve(gallery.size());
    for (std::size_t i = 0; i < gallery.size(); ++i) {
      const std::string item = name() + ": gallery item " + std::to_string(i);
      const Scan* scan = gallery[i].scan;
      if (scan == nullptr || scan->triangles.empty()) {
        throw Error(ErrorKind::kUsage,
                    item + (scan == nullptr ? " has no scan" : " has no triangles") +
                        " (the Embree matchers need the gallery mesh: the registered scan with "
                        "its triangles)");
      }
      meshes.emplace_back(*scan, item, device_);
    }
    meshes_ = std::move(meshes);  // prepare again replaces the scenes (the old ones are released)
  }

  MatchResult match(const Scan& probe, std::size_t item, const Eigen::Isometry3d& initial,
                    const IcpSettings& settings) const override {
    if (item >= meshes_.size()) {
      throw Error(ErrorKind::kUsage, name() + ": gallery item " + std::to_string(item) +
                                         " out of range (" + std::to_string(meshes_.size()) +
                                         " prepared)");
    }
    const bool normals = probe.normals.size() == probe.points.size();
    if (ray_ && !normals && !probe.empty()) {
      throw Error(ErrorKind::kUsage, name() + ": the probe has " +
                                         std::to_string(probe.normals.size()) + " normals for " +
                                         std::to_string(probe.points.size()) +
                                         " points (rays are cast along the probe normals)");
    }
    const EmbreeMesh& mesh = meshes_[item];
    const double radius = std::max(settings.tolerance_start_mm, settings.tolerance_end_mm);
    CorrespondenceFn step;
    if (ray_) {
      step = [&mesh, radius](const Eigen::Vector3d& p, const Eigen::Vector3d& n) {
        return mesh.ray(p, n, radius);
      };
    } else {
      step = [&mesh, radius](const Eigen::Vector3d& p, const Eigen::Vector3d&) {
        return mesh.closest(p, radius);
      };
    }
    return run_icp(probe.points, normals ? probe.normals : no_normals_, step, initial, settings);
  }

 private:
  bool ray_;
  std::shared_ptr<synth::EmbreeDevice> device_;
  std::vector<Eigen::Vector3f> no_normals_;  // a probe without (matching) normals
  std::vector<EmbreeMesh> meshes_;           // meshes_[i]: gallery item i's scene
};

}  // namespace

std::unique_ptr<Matcher> make_embree_matcher(bool ray) {
  return std::make_unique<EmbreeMatcher>(ray);
}

}  // namespace mpuface
