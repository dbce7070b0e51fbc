// Bilateral symmetry of a face about a plane through its nose tip: the fallback's frame and the
// refinement of the HK frame's x axis (detect.cpp) both search for the plane whose mirror image
// of the face lies closest to the face.
#include <algorithm>
#include <numbers>
#include <vector>

#include <Eigen/Geometry>

#include "face/crop.hpp"
#include "face/detect_parts.hpp"

namespace mpuface::landmarks_detail {

double symmetry_cost(const std::vector<Eigen::Vector3f>& points, const KdTree& tree,
                     const Eigen::Vector3d& origin, const Eigen::Vector3d& normal) {
  const double cap2 = 25.0;  // mm^2: a mirrored point with no partner costs at most 5 mm
  double sum = 0;
  for (const Eigen::Vector3f& p : points) {
    const Eigen::Vector3d q = p.cast<double>();
    const Eigen::Vector3d m = q - 2.0 * (q - origin).dot(normal) * normal;
    float d2 = 0;
    tree.nearest(m.cast<float>(), &d2);
    sum += std::min<double>(d2, cap2);
  }
  return points.empty() ? cap2 : sum / static_cast<double>(points.size());
}

Eigen::Vector3d SymmetrySearch::refine(const Eigen::Vector3d& x, double span_roll_deg,
                                       double span_yaw_deg, double step_deg) {
  const double deg = std::numbers::pi / 180.0;
  std::vector<Eigen::Vector3d> planes;  // the grid's normals, in the order the search takes them
  for (double roll = -span_roll_deg; roll <= span_roll_deg + 1e-9; roll += step_deg) {
    for (double yaw = -span_yaw_deg; yaw <= span_yaw_deg + 1e-9; yaw += step_deg) {
      planes.push_back(Eigen::AngleAxisd(yaw * deg, up) *
                       (Eigen::AngleAxisd(roll * deg, forward) * x));
    }
  }
  // Each plane's cost on its own thread (every cost summed in the points' order), the first
  // lowest in the grid's order: the result does not depend on the threads.
  std::vector<double> costs(planes.size());
  const auto count = static_cast<std::ptrdiff_t>(planes.size());
#pragma omp parallel for schedule(dynamic, 1)
  for (std::ptrdiff_t i = 0; i < count; ++i) {
    costs[static_cast<std::size_t>(i)] =
        symmetry_cost(points, tree, origin, planes[static_cast<std::size_t>(i)]);
  }
  Eigen::Vector3d best = x;
  double best_here = 1e300;
  for (std::size_t i = 0; i < planes.size(); ++i) {
    if (costs[i] < best_here) {
      best_here = costs[i];
      best = planes[i];
    }
  }
  best_cost = std::min(best_cost, best_here);
  return best;
}

Eigen::Isometry3d refine_frame_by_symmetry(const std::vector<SurfaceSample>& fine,
                                           const std::vector<char>& supported,
                                           const Eigen::Isometry3d& to_canonical) {
  std::vector<Eigen::Vector3f> pts;
  for (std::size_t i = 0; i < fine.size(); ++i) {
    if (!supported[i]) continue;
    const Eigen::Vector3f c = (to_canonical * fine[i].position.cast<double>()).cast<float>();
    if (in_upper_face(c)) pts.push_back(c);
  }
  if (pts.size() < 200) return to_canonical;
  std::vector<Eigen::Vector3f> probe;
  const std::size_t stride = std::max<std::size_t>(1, pts.size() / 800);
  for (std::size_t i = 0; i < pts.size(); i += stride) probe.push_back(pts[i]);
  const KdTree tree(pts);
  SymmetrySearch search{probe, tree, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitY(),
                        Eigen::Vector3d::UnitZ()};
  const Eigen::Vector3d x =
      search.refine(search.refine(Eigen::Vector3d::UnitX(), 6, 6, 1.5), 1.5, 1.5, 0.5);
  const Eigen::Vector3d y = (Eigen::Vector3d::UnitY() - x.y() * x).normalized();
  Eigen::Matrix3d r;
  r.row(0) = x.transpose();
  r.row(1) = y.transpose();
  r.row(2) = x.cross(y).transpose();
  Eigen::Isometry3d out = to_canonical;
  out.linear() = r * to_canonical.linear();
  out.translation() = r * to_canonical.translation();
  return out;
}

}  // namespace mpuface::landmarks_detail
