// Voxel-grid resampling: one real scan point a cell, so that normals and colours stay exact.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <string>
#include <vector>

#include "geometry/preprocess.hpp"
#include "mpuface/error.hpp"

namespace mpuface {

Scan resample_uniform(const Scan& scan, float spacing_mm) {
  if (!(spacing_mm > 0) || !std::isfinite(spacing_mm)) {
    throw Error(ErrorKind::kUsage,
                "resampling needs a positive, finite spacing, got " + std::to_string(spacing_mm));
  }
  Scan out;
  const std::size_t n = scan.points.size();
  if (n == 0) return out;
  if (n > std::numeric_limits<std::uint32_t>::max()) {
    throw Error(ErrorKind::kUsage, "resampling: too many points (" + std::to_string(n) + ")");
  }
  Eigen::Vector3f lo = scan.points.front();
  Eigen::Vector3f hi = lo;
  for (const Eigen::Vector3f& p : scan.points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  // Cells are counted from the bounding box's corner, so every key is small and non-negative.
  const double inv = 1.0 / static_cast<double>(spacing_mm);
  if (((hi - lo).cast<double>() * inv).maxCoeff() > 1e15) {
    throw Error(ErrorKind::kUsage, "resampling: spacing " + std::to_string(spacing_mm) +
                                       " mm is too fine for the scan's extent");
  }
  using Key = std::array<std::int64_t, 3>;
  std::vector<Key> keys(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d cell = (scan.points[i] - lo).cast<double>() * inv;
    for (int a = 0; a < 3; ++a) keys[i][a] = static_cast<std::int64_t>(std::floor(cell[a]));
  }
  // Points grouped by cell, cells in increasing (x, y, z) key order, points by index within one.
  std::vector<std::uint32_t> order(n);
  std::iota(order.begin(), order.end(), 0u);
  std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
    return keys[a] != keys[b] ? keys[a] < keys[b] : a < b;
  });

  const bool normals = scan.normals.size() == n;
  const bool colors = scan.colors.size() == n;
  for (std::size_t begin = 0; begin < n;) {
    std::size_t end = begin + 1;
    while (end < n && keys[order[end]] == keys[order[begin]]) ++end;
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    for (std::size_t e = begin; e < end; ++e) centroid += scan.points[order[e]].cast<double>();
    centroid /= static_cast<double>(end - begin);
    std::uint32_t best = order[begin];
    double best_d2 = std::numeric_limits<double>::infinity();
    for (std::size_t e = begin; e < end; ++e) {
      const double d2 = (scan.points[order[e]].cast<double>() - centroid).squaredNorm();
      if (d2 < best_d2) {  // strict: the lowest index wins a tie
        best_d2 = d2;
        best = order[e];
      }
    }
    out.points.push_back(scan.points[best]);
    if (normals) out.normals.push_back(scan.normals[best]);
    if (colors) out.colors.push_back(scan.colors[best]);
    begin = end;
  }
  return out;
}

Scan subsample_stride(const Scan& scan, std::size_t target) {
  const std::size_t stride =
      std::max<std::size_t>(1, scan.points.size() / std::max<std::size_t>(target, 1));
  if (stride == 1) return scan;
  Scan out;
  for (std::size_t i = 0; i < scan.points.size(); i += stride) {
    out.points.push_back(scan.points[i]);
    if (scan.has_normals()) out.normals.push_back(scan.normals[i]);
  }
  return out;
}

}  // namespace mpuface
