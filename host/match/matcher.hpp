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

// One (probe, gallery item) pair of a batch, aligned from `initial` (probe -> template frame).
struct MatchPair {
  std::size_t probe = 0;  // index into the batch's probes
  std::size_t item = 0;   // index into the prepared gallery
  Eigen::Isometry3d initial = Eigen::Isometry3d::Identity();
};

struct MatcherOptions {
  std::string device;  // OpenCL device spec for "adaptive" (cl::select_device); empty = default
  int threads = 0;     // OpenMP threads for the CPU matchers; 0 = the OpenMP default
};

class Matcher {
 public:
  virtual ~Matcher() = default;
  virtual std::string name() const = 0;
  // Where it runs, for reports and the service's metrics: the OpenCL platform and device for
  // "adaptive", "host CPU (OpenMP)" for the others.
  virtual std::string device() const { return "host CPU (OpenMP)"; }
  // Builds per-item acceleration structures (kd-tree, BVH); called once per gallery item.
  virtual void prepare(const std::vector<GalleryItem>& gallery) = 0;
  // One (probe, gallery item) pair from `initial`.
  virtual MatchResult match(const Scan& probe, std::size_t item, const Eigen::Isometry3d& initial,
                            const IcpSettings& settings) const = 0;
  // Many pairs at once (1:N identification, many probes). The default runs match() for each
  // pair, pairs in parallel (OpenMP, one thread a pair); the OpenCL matcher overrides it with one
  // launch. Results are in pair order and do not depend on the thread count.
  virtual std::vector<MatchResult> match_batch(const std::vector<const Scan*>& probes,
                                               const std::vector<MatchPair>& pairs,
                                               const IcpSettings& settings) const;
};

// "adaptive-cpu" (the oracle), "kdtree", "embree-closest", "embree-ray", "adaptive" (OpenCL).
// Unknown names: Error(kUsage) listing the known ones.
std::unique_ptr<Matcher> make_matcher(const std::string& name, const MatcherOptions& options = {});
// The names make_matcher knows, in the order the harness lists them.
std::vector<std::string> matcher_names();

}  // namespace mpuface
