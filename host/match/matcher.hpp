// Matchers (issue 6): one interface over the adaptive (SDF) correspondences and the baselines.
// A probe is a point set with normals in the canonical frame, cropped to the upper face; a
// gallery item is what enrollment stored for one template: the baked grid and the registered
// (cropped, canonical) scan with its mesh.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "bake/template.hpp"
#include "match/icp.hpp"
#include "mpuface/scan.hpp"

namespace mpuface {

struct GalleryItem {
  const Template* tmpl = nullptr;  // adaptive matchers
  const Scan* scan = nullptr;      // baselines (points, normals, triangles)
};

class Matcher {
 public:
  virtual ~Matcher() = default;
  virtual std::string name() const = 0;
  // Builds per-item acceleration structures (kd-tree, BVH); called once per gallery item.
  virtual void prepare(const std::vector<GalleryItem>& gallery) = 0;
  // One (probe, gallery item) pair from `initial`.
  virtual MatchResult match(const Scan& probe, std::size_t item, const Eigen::Isometry3d& initial,
                            const IcpSettings& settings) const = 0;
};

// "adaptive-cpu" (the oracle), "kdtree", "embree-closest", "embree-ray", "adaptive" (OpenCL).
// Unknown names: Error(kUsage) listing the known ones.
std::unique_ptr<Matcher> make_matcher(const std::string& name);

}  // namespace mpuface
