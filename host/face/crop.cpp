#include "face/crop.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "geometry/preprocess.hpp"

namespace mpuface {

namespace {

Eigen::Vector3f apply(const Eigen::Isometry3d& t, const Eigen::Vector3f& p) {
  return (t * p.cast<double>()).cast<float>();
}

// Normals turn with the rotation only; renormalised so that float rounding cannot accumulate.
Eigen::Vector3f rotate(const Eigen::Matrix3d& r, const Eigen::Vector3f& n) {
  return (r * n.cast<double>()).normalized().cast<float>();
}

}  // namespace

bool in_upper_face(const Eigen::Vector3f& p, const CropSettings& s) {
  const float ax = std::abs(p.x());
  if (!(p.y() >= -s.below_mm && p.y() <= s.above_mm && ax <= s.half_width_mm &&
        p.z() >= -s.depth_mm)) {
    return false;
  }
  // A radius larger than the box would round past its middle; clamp it to the box.
  const float r = std::min({s.corner_radius_mm, s.half_width_mm, 0.5f * (s.above_mm + s.below_mm)});
  if (!(r > 0)) return true;
  const float cx = s.half_width_mm - r, cy = -s.below_mm + r;  // centre of the corner arc
  if (ax <= cx || p.y() >= cy) return true;
  const float dx = ax - cx, dy = p.y() - cy;
  return dx * dx + dy * dy <= r * r;
}

Scan crop_upper_face(const Scan& scan, const Eigen::Isometry3d& to_canonical,
                     const CropSettings& s) {
  Scan out = transform_scan(scan, to_canonical);
  std::vector<char> keep(out.points.size());
  for (std::size_t i = 0; i < keep.size(); ++i) keep[i] = in_upper_face(out.points[i], s);
  keep_points(out, keep);  // also drops the triangles that lose a corner
  return out;
}

Scan transform_scan(const Scan& scan, const Eigen::Isometry3d& t) {
  const Eigen::Matrix3d r = t.rotation();
  Scan out = scan;
  for (Eigen::Vector3f& p : out.points) p = apply(t, p);
  for (Eigen::Vector3f& n : out.normals) n = rotate(r, n);
  return out;
}

}  // namespace mpuface
