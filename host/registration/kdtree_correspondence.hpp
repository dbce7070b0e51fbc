// The kd-tree correspondence step (Ben Amor et al., ICPR 2006): the kd-tree baseline matcher
// (make_kdtree_matcher, match/matchers.hpp) and the frame refinement against the mean face
// (face/frame_refine.hpp) both run it in the shared ICP loop (run_icp).
#pragma once

#include "geometry/kdtree.hpp"
#include "mpuface/scan.hpp"
#include "registration/icp.hpp"

namespace mpuface {

// For a transformed probe point p: y = the nearest gallery point. Point-to-plane: the normal is
// the gallery normal n_y (or, with `probe_normal`, the probe's normal n where it is not zero:
// IcpSettings::normal = kProbeNormal) and the distance the signed (p - y) . normal. Point-to-point:
// the normal is (p - y) / |p - y| (zero when p = y) and the distance |p - y|, so the point-to-plane
// term of the ICP solve is the point-to-point one. Invalid only when the tree is empty (or p is not
// finite). Const and allocation-free: safe to call from many threads at once. `tree` must index
// `scan.points`; point-to-plane needs `scan.normals`.
struct KdTreeCorrespondence {
  const KdTree* tree = nullptr;
  const Scan* scan = nullptr;
  bool point_to_plane = true;
  bool probe_normal = false;

  Correspondence operator()(const Eigen::Vector3d& p, const Eigen::Vector3d& n) const;
};

}  // namespace mpuface
