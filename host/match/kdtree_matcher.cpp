// The kd-tree ICP baseline (Ben Amor et al., ICPR 2006): each probe point corresponds to its
// nearest neighbour on the registered gallery scan (nanoflann through KdTree), point-to-plane with
// the gallery normal, or point-to-point. Trimming, the tolerance schedule, the solve and stopping
// are the shared loop's (run_icp), so the baseline differs from the adaptive matchers only in
// where a probe point lands.
#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "match/matchers.hpp"
#include "mpuface/error.hpp"
#include "registration/kdtree_correspondence.hpp"

namespace mpuface {

namespace {

class KdTreeMatcher final : public Matcher {
 public:
  KdTreeMatcher(bool point_to_plane, bool classic)
      : point_to_plane_(point_to_plane && !classic), classic_(classic) {}

  std::string name() const override {
    if (classic_) return "kdtree-classic";
    return point_to_plane_ ? "kdtree" : "kdtree-point-to-point";
  }

  void prepare(const std::vector<GalleryItem>& gallery) override {
    std::vector<const Scan*> scans;
    std::vector<KdTree> trees;
    scans.reserve(gallery.size());
    trees.reserve(gallery.size());
    for (std::size_t i = 0; i < gallery.size(); ++i) {
      const Scan* scan = gallery[i].scan ? gallery[i].scan : &empty_;
      if (point_to_plane_ && scan->normals.size() != scan->points.size()) {
        throw Error(ErrorKind::kUsage, "kdtree matcher: gallery item " + std::to_string(i) +
                                           " has " + std::to_string(scan->normals.size()) +
                                           " normals for " + std::to_string(scan->points.size()) +
                                           " points (point-to-plane needs one per point)");
      }
      scans.push_back(scan);
      trees.emplace_back(scan->points);
    }
    scans_ = std::move(scans);
    trees_ = std::move(trees);
  }

  MatchResult match(const Scan& probe, std::size_t item, const Eigen::Isometry3d& initial,
                    const IcpSettings& settings) const override {
    if (item >= trees_.size()) {
      throw Error(ErrorKind::kUsage, "kdtree matcher: gallery item " + std::to_string(item) +
                                         " out of range (" + std::to_string(trees_.size()) +
                                         " prepared)");
    }
    const KdTreeCorrespondence step{&trees_[item], scans_[item], point_to_plane_,
                                    settings.normal == CorrespondenceNormal::kProbeNormal};
    const bool normals = probe.normals.size() == probe.points.size();
    IcpSettings icp = settings;
    if (classic_) {
      // The classic ICP of the papers' baselines (Besl & McKay; Mahoor's "ICP" column): every
      // point counts at every iteration, so T is effectively infinite. Probe and target are the
      // whole faces the caller gives (matcher_whole_face), not the upper-face crops.
      icp.tolerance_start_mm = icp.tolerance_end_mm = kClassicToleranceMm;
      icp.weighting = {false, false};  // every point the same, as in the papers
    } else if (!point_to_plane_) {
      // Point-to-point steps along each residual stall under the height weights (an exact moved
      // copy of a face stopped 0.63 mm RMS off): its alignment stays unweighted, its score not.
      icp.weighting.alignment = false;
    }
    return run_icp(probe.points, normals ? probe.normals : no_normals_, CorrespondenceFn(step),
                   initial, icp);
  }

 private:
  static constexpr double kClassicToleranceMm = 1e9;
  bool point_to_plane_;
  bool classic_;
  Scan empty_;                               // stands in for a missing gallery scan
  std::vector<Eigen::Vector3f> no_normals_;  // a probe without (matching) normals
  std::vector<const Scan*> scans_;
  std::vector<KdTree> trees_;  // trees_[i] indexes scans_[i]->points
};

}  // namespace

std::unique_ptr<Matcher> make_kdtree_matcher(bool point_to_plane) {
  return std::make_unique<KdTreeMatcher>(point_to_plane, false);
}

std::unique_ptr<Matcher> make_kdtree_classic_matcher() {
  return std::make_unique<KdTreeMatcher>(false, true);
}

}  // namespace mpuface
