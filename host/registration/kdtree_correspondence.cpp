// The kd-tree correspondence step (Ben Amor et al., ICPR 2006): y = the nearest gallery point.
#include "registration/kdtree_correspondence.hpp"

#include <cstdint>

namespace mpuface {

Correspondence KdTreeCorrespondence::operator()(const Eigen::Vector3d& p,
                                                const Eigen::Vector3d& n) const {
  Correspondence c;
  const std::int64_t i = tree->nearest(p.cast<float>());
  if (i < 0) return c;
  const auto k = static_cast<std::size_t>(i);
  c.target = scan->points[k].cast<double>();
  const Eigen::Vector3d d = p - c.target;
  if (point_to_plane) {
    c.normal = probe_normal && n.squaredNorm() > 0 ? n : scan->normals[k].cast<double>();
    c.distance = d.dot(c.normal);
  } else {
    c.distance = d.norm();
    if (c.distance > 0) c.normal = d / c.distance;  // p = y: zero, the term adds nothing
  }
  c.valid = true;
  return c;
}

}  // namespace mpuface
