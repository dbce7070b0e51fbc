#include "face/frame.hpp"

#include <cmath>
#include <numbers>
#include <string>

#include <Eigen/SVD>

#include "mpuface/error.hpp"

namespace mpuface {

namespace {

// Below this distance (mm) of the nose tip from the eye line the triangle has no plane: y0 would
// be noise. Far below any face (the nose sits ~40 mm off the eye line) and far above rounding.
constexpr double kMinNoseOffsetMm = 1e-3;

// A point set whose second principal spread is below this share of the first is treated as
// collinear: its rotation about that line is undetermined. Relative, so that it holds in any unit.
constexpr double kCollinearRatio = 1e-10;

bool finite(const Eigen::Vector3d& v) {
  return v.allFinite();
}

std::string mm(double v) {
  return std::to_string(v) + " mm";
}

// Weighted scatter matrix of points about their weighted centroid.
Eigen::Matrix3d scatter(const std::vector<Eigen::Vector3d>& p, const std::vector<double>& w,
                        const Eigen::Vector3d& c) {
  Eigen::Matrix3d s = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < p.size(); ++i) s += w[i] * (p[i] - c) * (p[i] - c).transpose();
  return s;
}

bool collinear(const Eigen::Matrix3d& scatter_matrix) {
  const Eigen::Vector3d ev = Eigen::JacobiSVD<Eigen::Matrix3d>(scatter_matrix).singularValues();
  return !(ev(0) > 0) || ev(1) <= kCollinearRatio * ev(0);
}

}  // namespace

Eigen::Isometry3d canonical_transform(const FaceTriangle& t, const FrameSettings& s) {
  if (!finite(t.nose_tip) || !finite(t.right_eye_inner) || !finite(t.left_eye_inner)) {
    throw Error(ErrorKind::kUsage, "face triangle has a non-finite landmark");
  }
  const Eigen::Vector3d across = t.left_eye_inner - t.right_eye_inner;
  const double eye_distance = across.norm();
  if (!(eye_distance >= s.min_eye_distance_mm)) {
    throw Error(ErrorKind::kUsage, "degenerate face triangle: inner eye corners " +
                                       mm(eye_distance) + " apart (minimum " +
                                       mm(s.min_eye_distance_mm) + ")");
  }
  const Eigen::Vector3d x = across / eye_distance;
  const Eigen::Vector3d up = 0.5 * (t.right_eye_inner + t.left_eye_inner) - t.nose_tip;
  const Eigen::Vector3d up_orth = up - up.dot(x) * x;
  if (!(up_orth.norm() >= kMinNoseOffsetMm)) {
    throw Error(ErrorKind::kUsage, "degenerate face triangle: the nose tip lies on the eye line");
  }
  const Eigen::Vector3d y0 = up_orth.normalized();
  const Eigen::Vector3d z0 = x.cross(y0);
  // Turn (y0, z0) about x by the tilt: y0 leans back with the eye corners, y stands upright.
  const double a = s.tilt_deg * std::numbers::pi / 180.0;
  const Eigen::Vector3d y = std::cos(a) * y0 + std::sin(a) * z0;
  const Eigen::Vector3d z = std::cos(a) * z0 - std::sin(a) * y0;

  Eigen::Matrix3d r;
  r.row(0) = x.transpose();
  r.row(1) = y.transpose();
  r.row(2) = z.transpose();
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = r;
  out.translation() = -r * t.nose_tip;
  return out;
}

Eigen::Isometry3d kabsch(const std::vector<Eigen::Vector3d>& src,
                         const std::vector<Eigen::Vector3d>& dst,
                         const std::vector<double>& weights) {
  if (src.size() != dst.size()) {
    throw Error(ErrorKind::kUsage, "kabsch: " + std::to_string(src.size()) + " source but " +
                                       std::to_string(dst.size()) + " target points");
  }
  if (!weights.empty() && weights.size() != src.size()) {
    throw Error(ErrorKind::kUsage, "kabsch: " + std::to_string(weights.size()) + " weights for " +
                                       std::to_string(src.size()) + " points");
  }
  std::vector<double> w = weights.empty() ? std::vector<double>(src.size(), 1.0) : weights;
  double total = 0;
  std::size_t used = 0;
  Eigen::Vector3d cs = Eigen::Vector3d::Zero(), cd = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < src.size(); ++i) {
    if (!(w[i] >= 0) || !std::isfinite(w[i]) || !finite(src[i]) || !finite(dst[i])) {
      throw Error(ErrorKind::kUsage, "kabsch: point " + std::to_string(i) +
                                         " has a negative or non-finite weight or coordinate");
    }
    if (w[i] == 0) continue;
    total += w[i];
    ++used;
    cs += w[i] * src[i];
    cd += w[i] * dst[i];
  }
  if (used < 3) {
    throw Error(ErrorKind::kUsage,
                "kabsch: needs at least 3 points of positive weight, got " + std::to_string(used));
  }
  cs /= total;
  cd /= total;
  // Both sets must span a plane: a line leaves the rotation about it free.
  if (collinear(scatter(src, w, cs)) || collinear(scatter(dst, w, cd))) {
    throw Error(ErrorKind::kUsage, "kabsch: the points are collinear");
  }
  Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < src.size(); ++i)
    h += w[i] * (src[i] - cs) * (dst[i] - cd).transpose();
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
  // The best orthogonal matrix may be a reflection (mirror-image or coplanar noisy sets); flipping
  // the axis of the smallest singular value gives the best proper rotation instead.
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  if ((svd.matrixV() * svd.matrixU().transpose()).determinant() < 0) d(2, 2) = -1;
  const Eigen::Matrix3d r = svd.matrixV() * d * svd.matrixU().transpose();
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = r;
  out.translation() = cd - r * cs;
  return out;
}

double rotation_angle_deg(const Eigen::Matrix3d& r) {
  return Eigen::AngleAxisd(r).angle() * 180.0 / std::numbers::pi;
}

}  // namespace mpuface
