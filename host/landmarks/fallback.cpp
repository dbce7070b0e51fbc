// The fallback for faces where the HK triple fails (issue 5): the nose tip by protrusion, the
// face's vertical by PCA, and the sagittal plane by a coarse rotation search for bilateral
// symmetry (mirror the face about candidate planes through the tip and keep the plane whose
// mirror image lies closest to the face).
#include <algorithm>
#include <cmath>
#include <numbers>

#include <Eigen/Eigenvalues>

#include "landmarks/detect_parts.hpp"

namespace mpuface::landmarks_detail {

namespace {

double symmetry_cost(const std::vector<Eigen::Vector3f>& pts, const KdTree& tree,
                     const Eigen::Vector3d& origin, const Eigen::Vector3d& normal) {
  const double cap2 = 25.0;  // mm^2: a mirrored point with no partner costs at most 5 mm
  double sum = 0;
  for (const Eigen::Vector3f& p : pts) {
    const Eigen::Vector3d q = p.cast<double>();
    const Eigen::Vector3d m = q - 2.0 * (q - origin).dot(normal) * normal;
    float d2 = 0;
    tree.nearest(m.cast<float>(), &d2);
    sum += std::min<double>(d2, cap2);
  }
  return sum / static_cast<double>(pts.size());
}

}  // namespace

bool symmetry_fallback(const std::vector<SurfaceSample>& fine, const Eigen::Vector3d& forward,
                       const LandmarkSettings& s, LandmarkResult& r) {
  std::vector<Eigen::Vector3f> pts;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const SurfaceSample& f : fine) {
    if (f.ok) {
      pts.push_back(f.position);
      centroid += f.position.cast<double>();
    }
  }
  if (pts.size() < 50) return false;
  centroid /= static_cast<double>(pts.size());

  // Vertical: the face's longest in-plane axis, signed to the scan's +y (scans are upright).
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3f& p : pts) {
    const Eigen::Vector3d d = p.cast<double>() - centroid;
    cov += d * d.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  Eigen::Vector3d up = eig.eigenvectors().col(2);
  up -= up.dot(forward) * forward;
  if (up.norm() < 1e-6) return false;
  up.normalize();
  if (up.y() < 0) up = -up;

  // Nose tip: the most protruding point within 60 mm of the centroid across the face.
  const Eigen::Vector3f* tip = nullptr;
  for (const Eigen::Vector3f& p : pts) {
    Eigen::Vector3d d = p.cast<double>() - centroid;
    d -= d.dot(forward) * forward;
    if (d.norm() > 60.0) continue;
    if (!tip || p.cast<double>().dot(forward) > tip->cast<double>().dot(forward)) tip = &p;
  }
  if (!tip) return false;
  const Eigen::Vector3d nose = tip->cast<double>();

  // The mirror test uses the points near the tip (the upper face, least changed by expression).
  std::vector<Eigen::Vector3f> near;
  const std::size_t stride = std::max<std::size_t>(1, pts.size() / 1500);
  for (std::size_t i = 0; i < pts.size(); i += stride) {
    if ((pts[i].cast<double>() - nose).norm() < 70.0) near.push_back(pts[i]);
  }
  if (near.size() < 30) return false;
  const KdTree tree(pts);
  const Eigen::Vector3d x0 = up.cross(forward).normalized();
  // Coarse-to-fine: 6 degree steps over roll +-30 and yaw +-45, then 1.5 degree steps around
  // the best.
  double best_cost = 1e300;
  Eigen::Vector3d best_x = x0;
  double best_roll = 0, best_yaw = 0;
  const double deg = std::numbers::pi / 180.0;
  const auto search = [&](double roll0, double yaw0, double span_roll, double span_yaw,
                          double step) {
    for (double roll = roll0 - span_roll; roll <= roll0 + span_roll + 1e-9; roll += step) {
      for (double yaw = yaw0 - span_yaw; yaw <= yaw0 + span_yaw + 1e-9; yaw += step) {
        const Eigen::Vector3d x =
            Eigen::AngleAxisd(yaw * deg, up) * (Eigen::AngleAxisd(roll * deg, forward) * x0);
        const double cost = symmetry_cost(near, tree, nose, x);
        if (cost < best_cost) {
          best_cost = cost;
          best_x = x;
          best_roll = roll;
          best_yaw = yaw;
        }
      }
    }
  };
  search(0, 0, 30, 45, 6);
  search(best_roll, best_yaw, 4.5, 4.5, 1.5);
  // Frame: x across the sagittal plane, y the vertical orthogonalised against it, z = x cross y.
  Eigen::Vector3d y = up - up.dot(best_x) * best_x;
  y.normalize();
  Eigen::Matrix3d rot;
  rot.row(0) = best_x.transpose();
  rot.row(1) = y.transpose();
  rot.row(2) = best_x.cross(y).transpose();
  r.method = LandmarkMethod::kFallback;
  r.nose_tip = {nose, 0.3, true};
  r.confidence = std::clamp(1.0 - std::sqrt(best_cost) / 5.0, 0.0, 1.0) * 0.3;
  r.to_canonical.setIdentity();
  r.to_canonical.linear() = rot;
  r.to_canonical.translation() = -(rot * nose);
  // The eye corners are not found; report where a typical face has them, confidence 0.
  const Eigen::Isometry3d back = r.to_canonical.inverse();
  r.right_eye_inner = {back * Eigen::Vector3d(-16.5, 30, -30), 0, false};
  r.left_eye_inner = {back * Eigen::Vector3d(16.5, 30, -30), 0, false};
  (void)s;
  return true;
}

}  // namespace mpuface::landmarks_detail
