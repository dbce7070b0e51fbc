// The naive peer "kdtree-centroid" (kdtree_centroid.hpp): the preparation of a raw capture (the
// cut around the point nearest the camera, the voxel grid, normals) and point-to-plane ICP
// (Chen & Medioni 1992) from the centroids, in the shared loop (run_icp) with the registration
// module's kd-tree correspondence. What makes it Open3D's registration_icp rather than our
// kdtree baseline: a fixed maximum correspondence distance on the Euclidean nearest-neighbour
// distance (no tolerance schedule, no trimming of the worst points), the target's normals, and
// the inlier RMSE of those Euclidean distances as the result.
#include "match/kdtree_centroid.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "core/format.hpp"
#include "geometry/kdtree.hpp"
#include "geometry/preprocess.hpp"
#include "match/matchers.hpp"
#include "mpuface/error.hpp"
#include "registration/kdtree_correspondence.hpp"

namespace mpuface {
namespace {

using VoxelKey = std::array<std::int32_t, 3>;

// The indices of the points within `radius` of the point of largest z (the first of ties).
std::vector<std::size_t> near_apex(const Scan& raw, float radius) {
  std::size_t apex = 0;
  for (std::size_t i = 1; i < raw.points.size(); ++i) {
    if (raw.points[i].z() > raw.points[apex].z()) apex = i;
  }
  const Eigen::Vector3f a = raw.points[apex];
  const float r2 = radius * radius;
  std::vector<std::size_t> kept;
  for (std::size_t i = 0; i < raw.points.size(); ++i) {
    if ((raw.points[i] - a).squaredNorm() <= r2) kept.push_back(i);
  }
  return kept;
}

// One centroid a voxel (and the voxel's mean normal when `normals`), voxels in index order. The
// grid starts half a voxel below the kept points' bounding box, as Open3D's VoxelDownSample.
// Returns false when a voxel's normals cancel out (the caller then estimates them all).
bool voxel_centroids(const Scan& raw, const std::vector<std::size_t>& kept, float voxel,
                     bool normals, Scan& out) {
  Eigen::Vector3f lo = raw.points[kept.front()];
  for (const std::size_t i : kept) lo = lo.cwiseMin(raw.points[i]);
  const Eigen::Vector3f origin = lo - Eigen::Vector3f::Constant(0.5f * voxel);
  std::vector<std::pair<VoxelKey, std::size_t>> keyed;
  keyed.reserve(kept.size());
  for (const std::size_t i : kept) {
    const Eigen::Vector3f c = (raw.points[i] - origin) / voxel;
    keyed.push_back({{static_cast<std::int32_t>(std::floor(c.x())),
                      static_cast<std::int32_t>(std::floor(c.y())),
                      static_cast<std::int32_t>(std::floor(c.z()))},
                     i});
  }
  std::sort(keyed.begin(), keyed.end());  // by voxel, then by point index: a fixed sum order
  bool normals_ok = normals;
  for (std::size_t b = 0; b < keyed.size();) {
    std::size_t e = b;
    Eigen::Vector3d p = Eigen::Vector3d::Zero(), n = Eigen::Vector3d::Zero();
    for (; e < keyed.size() && keyed[e].first == keyed[b].first; ++e) {
      p += raw.points[keyed[e].second].cast<double>();
      if (normals) n += raw.normals[keyed[e].second].cast<double>();
    }
    out.points.push_back((p / static_cast<double>(e - b)).cast<float>());
    if (normals) {
      const double len = n.norm();
      if (!(len > 1e-6)) normals_ok = false;
      out.normals.push_back(len > 0 ? Eigen::Vector3f((n / len).cast<float>())
                                    : Eigen::Vector3f::UnitZ());
    }
    b = e;
  }
  return normals_ok;
}

Eigen::Vector3d centroid(const Scan& s) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3f& p : s.points) c += p.cast<double>();
  return c / static_cast<double>(std::max<std::size_t>(s.points.size(), 1));
}

// A scan as prepare_centroid_scan gives it: enough points, one normal each.
void check_prepared(const Scan& s, const std::string& what, const CentroidSettings& settings) {
  if (s.points.size() < settings.min_points) {
    throw Error(ErrorKind::kParse, "kdtree-centroid: " + what + " has " +
                                       std::to_string(s.points.size()) + " points (need at least " +
                                       std::to_string(settings.min_points) + ")");
  }
  if (s.normals.size() != s.points.size()) {
    throw Error(ErrorKind::kParse, "kdtree-centroid: " + what + " has " +
                                       std::to_string(s.normals.size()) + " normals for " +
                                       std::to_string(s.points.size()) +
                                       " points (point-to-plane needs one a point)");
  }
}

class KdTreeCentroidMatcher final : public Matcher {
 public:
  explicit KdTreeCentroidMatcher(const CentroidSettings& settings) : settings_(settings) {}

  std::string name() const override { return "kdtree-centroid"; }

  void prepare(const std::vector<GalleryItem>& gallery) override {
    std::vector<const Scan*> scans;
    std::vector<KdTree> trees;
    std::vector<Eigen::Vector3d> centroids;
    for (std::size_t i = 0; i < gallery.size(); ++i) {
      const std::string what = "gallery item " + std::to_string(i);
      if (!gallery[i].scan)
        throw Error(ErrorKind::kUsage, "kdtree-centroid: " + what + " has no scan");
      check_prepared(*gallery[i].scan, what, settings_);
      scans.push_back(gallery[i].scan);
      trees.emplace_back(gallery[i].scan->points);
      centroids.push_back(centroid(*gallery[i].scan));
    }
    scans_ = std::move(scans);
    trees_ = std::move(trees);
    centroids_ = std::move(centroids);
  }

  MatchResult match(const Scan& probe, std::size_t item, const Eigen::Isometry3d& initial,
                    const IcpSettings& settings) const override {
    if (item >= trees_.size()) {
      throw Error(ErrorKind::kUsage, "kdtree-centroid: gallery item " + std::to_string(item) +
                                         " out of range (" + std::to_string(trees_.size()) +
                                         " prepared)");
    }
    check_prepared(probe, "the probe", settings_);
    // Open3D's loop: a fixed maximum distance at every iteration (the "schedule" is one value
    // from the first iteration on, so the motion test may stop it early), the target's normals.
    IcpSettings icp = settings;
    icp.max_iterations = settings_.iterations;
    icp.tolerance_start_mm = icp.tolerance_end_mm = settings_.max_correspondence_mm;
    icp.schedule_iterations = 1;
    icp.weighting = {false, false};  // raw captures: no canonical frame, every point the same
    const KdTreeCorrespondence nearest{&trees_[item], scans_[item], true, false};
    const CorrespondenceFn correspond = [&nearest](const Eigen::Vector3d& p,
                                                   const Eigen::Vector3d& n) {
      Correspondence c = nearest(p, n);
      // Rejection and the RMSE on the Euclidean distance (the solve still uses (p - y) . n_y).
      if (c.valid) c.distance = (p - c.target).norm();
      return c;
    };
    // The centroid step: the moved probe's centroid onto the gallery scan's, rotation kept.
    Eigen::Isometry3d start = initial;
    start.pretranslate(centroids_[item] - initial * centroid(probe));
    MatchResult r = run_icp(probe.points, {}, correspond, start, icp);
    r.score = r.inliers > 0 && std::isfinite(r.mse_mm2) ? 1.0 / (1.0 + r.mse_mm2) : 0.0;
    return r;
  }

 private:
  CentroidSettings settings_;
  std::vector<const Scan*> scans_;
  std::vector<KdTree> trees_;  // trees_[i] indexes scans_[i]->points
  std::vector<Eigen::Vector3d> centroids_;
};

}  // namespace

Scan prepare_centroid_scan(const Scan& raw, const std::string& name,
                           const CentroidSettings& settings) {
  if (raw.points.empty()) {
    throw Error(ErrorKind::kParse, name + ": kdtree-centroid: the scan has no points");
  }
  if (!(settings.voxel_mm > 0) || !(settings.crop_radius_mm > 0)) {
    throw Error(ErrorKind::kUsage, "kdtree-centroid: the voxel and the cut radius must be > 0");
  }
  const std::vector<std::size_t> kept = near_apex(raw, settings.crop_radius_mm);
  Scan out;
  const bool normals = raw.normals.size() == raw.points.size();
  if (!voxel_centroids(raw, kept, settings.voxel_mm, normals, out)) out.normals.clear();
  if (out.points.size() < settings.min_points) {
    throw Error(ErrorKind::kParse,
                name + ": kdtree-centroid: " + std::to_string(out.points.size()) +
                    " points within " + format("%g", static_cast<double>(settings.crop_radius_mm)) +
                    " mm of the point nearest the camera after the voxel grid (need at least " +
                    std::to_string(settings.min_points) + ")");
  }
  if (out.normals.size() != out.points.size()) estimate_normals(out);
  return out;
}

std::unique_ptr<Matcher> make_kdtree_centroid_matcher(const CentroidSettings& settings) {
  return std::make_unique<KdTreeCentroidMatcher>(settings);
}

}  // namespace mpuface
