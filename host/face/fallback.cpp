// The fallback for faces where the HK triple fails: the nose tip by protrusion, the
// face's vertical by PCA, and the sagittal plane by a coarse rotation search for bilateral
// symmetry (mirror the face about candidate planes through the tip and keep the plane whose
// mirror image lies closest to the face).
#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include <Eigen/Eigenvalues>

#include "core/format.hpp"
#include "face/detect_parts.hpp"

namespace mpuface::landmarks_detail {

namespace {

// Vertical: the face's longest in-plane axis (PCA), signed to the scan's +y (scans are upright).
// False when it is parallel to the view.
bool face_vertical(const std::vector<Eigen::Vector3f>& pts, const Eigen::Vector3d& centroid,
                   const Eigen::Vector3d& forward, Eigen::Vector3d& up) {
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3f& p : pts) {
    const Eigen::Vector3d d = p.cast<double>() - centroid;
    cov += d * d.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  up = eig.eigenvectors().col(2);
  up -= up.dot(forward) * forward;
  if (up.norm() < 1e-6) return false;
  up.normalize();
  if (up.y() < 0) up = -up;
  return true;
}

// Nose tip: the most protruding point within 60 mm of the centroid across the face.
const Eigen::Vector3f* protruding_tip(const std::vector<Eigen::Vector3f>& pts,
                                      const Eigen::Vector3d& centroid,
                                      const Eigen::Vector3d& forward) {
  const Eigen::Vector3f* tip = nullptr;
  for (const Eigen::Vector3f& p : pts) {
    Eigen::Vector3d d = p.cast<double>() - centroid;
    d -= d.dot(forward) * forward;
    if (d.norm() > 60.0) continue;
    if (!tip || p.cast<double>().dot(forward) > tip->cast<double>().dot(forward)) tip = &p;
  }
  return tip;
}

// A nose stands out of the face: the tip's height over the ring 25-40 mm around it (a plane
// gives 0, a head-sized sphere ~6 mm, a nose ~15-30 mm).
double nose_protrusion(const std::vector<Eigen::Vector3f>& pts, const Eigen::Vector3d& nose,
                       const Eigen::Vector3d& forward) {
  double ring = 0;
  std::size_t ring_n = 0;
  for (const Eigen::Vector3f& p : pts) {
    Eigen::Vector3d d = p.cast<double>() - nose;
    const double along = d.dot(forward);
    d -= along * forward;
    if (d.norm() >= 25.0 && d.norm() <= 40.0) {
      ring += along;
      ++ring_n;
    }
  }
  return ring_n ? -ring / static_cast<double>(ring_n) : 0.0;
}

// The fallback's result: x across the sagittal plane, y the vertical orthogonalised against it,
// z = x cross y, the origin at the tip; the eye corners are not found, so they are reported
// where a typical face has them, with confidence 0.
void fallback_frame(const Eigen::Vector3d& nose, const Eigen::Vector3d& up,
                    const Eigen::Vector3d& best_x, double best_cost, LandmarkResult& r) {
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
  place_eye_placeholders(r);
}

}  // namespace

void place_eye_placeholders(LandmarkResult& r) {
  const Eigen::Isometry3d back = r.to_canonical.inverse();
  r.right_eye_inner = {back * Eigen::Vector3d(-16.5, 30, -30), 0, false};
  r.left_eye_inner = {back * Eigen::Vector3d(16.5, 30, -30), 0, false};
}

bool symmetry_fallback(const std::vector<SurfaceSample>& fine, const Eigen::Vector3d& forward,
                       const LandmarkSettings& s, LandmarkResult& r, std::string& why) {
  why = "too few surface samples for the symmetry search";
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
  Eigen::Vector3d up;
  if (!face_vertical(pts, centroid, forward, up)) return false;
  const Eigen::Vector3f* tip = protruding_tip(pts, centroid, forward);
  if (!tip) return false;
  const Eigen::Vector3d nose = tip->cast<double>();
  const double protrusion = nose_protrusion(pts, nose, forward);
  if (protrusion < s.fallback_min_protrusion_mm) {
    why = "nothing stands out like a nose (the most protruding point is " + fixed(protrusion, 1) +
          " mm above the surface 25-40 mm around it; a nose is >= " +
          fixed(s.fallback_min_protrusion_mm, 1) + " mm)";
    return false;
  }

  // The mirror test uses the points near the tip (the upper face, least changed by expression).
  std::vector<Eigen::Vector3f> near;
  const std::size_t stride = std::max<std::size_t>(1, pts.size() / 1500);
  for (std::size_t i = 0; i < pts.size(); i += stride) {
    if ((pts[i].cast<double>() - nose).norm() < 70.0) near.push_back(pts[i]);
  }
  if (near.size() < 30) return false;
  const KdTree tree(pts);
  const Eigen::Vector3d x0 = up.cross(forward).normalized();
  // Coarse-to-fine: 6 degree steps over roll +-30 and yaw +-45, then 1.5 degree steps.
  SymmetrySearch search{near, tree, nose, up, forward};
  const Eigen::Vector3d best_x = search.refine(search.refine(x0, 30, 45, 6), 4.5, 4.5, 1.5);
  const double best_cost = search.best_cost;
  if (std::sqrt(best_cost) > s.fallback_max_asymmetry_mm) {
    why = "not mirror-symmetric like a face (the best plane leaves " +
          fixed(std::sqrt(best_cost), 1) + " mm RMS, limit " +
          fixed(s.fallback_max_asymmetry_mm, 1) + " mm)";
    return false;
  }
  fallback_frame(nose, up, best_x, best_cost, r);
  return true;
}

}  // namespace mpuface::landmarks_detail
