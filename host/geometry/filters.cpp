// Point removal: isolated range spikes, statistical outliers, and the compaction that both end
// with (points, normals, colours and triangles stay aligned).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include "geometry/kdtree.hpp"
#include "geometry/preprocess.hpp"
#include "mpuface/error.hpp"

namespace mpuface {

namespace {

struct Plane {
  Eigen::Vector3f normal;
  Eigen::Vector3f point;
  float distance(const Eigen::Vector3f& p) const { return std::abs(normal.dot(p - point)); }
};

// The least-squares plane through pts[idx[i]] for the selected i, or nothing when those points
// lie (nearly) on a line.
std::optional<Plane> fit_plane(const std::vector<Eigen::Vector3f>& pts,
                               const std::vector<std::uint32_t>& idx,
                               const std::vector<char>& use) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  int count = 0;
  for (std::size_t i = 0; i < idx.size(); ++i) {
    if (!use[i]) continue;
    mean += pts[idx[i]].cast<double>();
    ++count;
  }
  if (count < 3) return std::nullopt;
  mean /= count;
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < idx.size(); ++i) {
    if (!use[i]) continue;
    const Eigen::Vector3d d = pts[idx[i]].cast<double>() - mean;
    cov.noalias() += d * d.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(cov);
  const Eigen::Vector3d& values = solver.eigenvalues();  // increasing
  if (!(values(1) > 1e-6 * values(2))) return std::nullopt;
  return Plane{solver.eigenvectors().col(0).cast<float>(), mean.cast<float>()};
}

// The plane of a neighbourhood, robust to a few other spikes among the neighbours: every
// non-degenerate triple of the (up to 8) nearest neighbours proposes a plane, the one with the
// lowest truncated squared residual over all neighbours wins (MSAC: sum of min(d^2, tol^2)), and
// it is refitted by least squares to the neighbours within `tolerance` of it. A plain
// least-squares fit would be dragged upright by one far neighbour and hide a second spike next
// to it; counting inliers alone would prefer a steep plane through the spike that passes
// within one spacing of every surface point.
std::optional<Plane> robust_plane(const std::vector<Eigen::Vector3f>& pts,
                                  const std::vector<std::uint32_t>& nb, float tolerance,
                                  std::vector<char>& inliers) {
  const std::size_t m = std::min<std::size_t>(nb.size(), 8);
  const float cap = tolerance * tolerance;
  // The neighbours copied once into a contiguous block: every triple's cost reads them all.
  thread_local std::vector<Eigen::Vector3f> q;
  q.resize(nb.size());
  for (std::size_t i = 0; i < nb.size(); ++i) q[i] = pts[nb[i]];
  std::optional<Plane> best;
  float best_cost = std::numeric_limits<float>::infinity();
  for (std::size_t a = 0; a < m; ++a) {
    for (std::size_t b = a + 1; b < m; ++b) {
      for (std::size_t c = b + 1; c < m; ++c) {
        const Eigen::Vector3f e1 = q[b] - q[a];
        const Eigen::Vector3f e2 = q[c] - q[a];
        const Eigen::Vector3f cross = e1.cross(e2);
        const float area = cross.norm();
        if (!(area > 1e-3f * e1.norm() * e2.norm())) continue;  // (nearly) collinear
        const Plane plane{cross / area, q[a]};
        float cost = 0;
        for (const Eigen::Vector3f& p : q) {
          const float d = plane.distance(p);
          cost += std::min(d * d, cap);
        }
        if (cost < best_cost) {
          best = plane;
          best_cost = cost;
        }
      }
    }
  }
  if (!best) return std::nullopt;
  inliers.resize(nb.size());
  for (std::size_t i = 0; i < nb.size(); ++i) inliers[i] = best->distance(q[i]) <= tolerance;
  return fit_plane(pts, nb, inliers);
}

// The k nearest neighbours of point i, without i itself (or, among more than k duplicates of it,
// the first k returned).
void neighbours_without(const KdTree& tree, const std::vector<Eigen::Vector3f>& pts, std::size_t i,
                        std::size_t k, std::vector<std::uint32_t>& idx, std::vector<float>& d2,
                        std::vector<std::uint32_t>& nb, std::vector<float>* nb_d2) {
  tree.knn(pts[i], static_cast<int>(k + 1), idx, d2);
  nb.clear();
  if (nb_d2) nb_d2->clear();
  for (std::size_t e = 0; e < idx.size() && nb.size() < k; ++e) {
    if (idx[e] == i) continue;
    nb.push_back(idx[e]);
    if (nb_d2) nb_d2->push_back(d2[e]);
  }
}

}  // namespace

std::size_t keep_points(Scan& scan, const std::vector<char>& keep) {
  const std::size_t n = scan.points.size();
  if (keep.size() != n) {
    throw Error(ErrorKind::kUsage, "keep_points: " + std::to_string(keep.size()) + " flags for " +
                                       std::to_string(n) + " points");
  }
  if ((scan.has_normals() && scan.normals.size() != n) ||
      (scan.has_colors() && scan.colors.size() != n)) {
    throw Error(ErrorKind::kUsage, "keep_points: normals or colours do not match the points");
  }
  constexpr std::uint32_t kGone = std::numeric_limits<std::uint32_t>::max();
  std::vector<std::uint32_t> remap(n, kGone);
  std::size_t kept = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!keep[i]) continue;
    remap[i] = static_cast<std::uint32_t>(kept);
    scan.points[kept] = scan.points[i];
    if (scan.has_normals()) scan.normals[kept] = scan.normals[i];
    if (scan.has_colors()) scan.colors[kept] = scan.colors[i];
    ++kept;
  }
  scan.points.resize(kept);
  if (scan.has_normals()) scan.normals.resize(kept);
  if (scan.has_colors()) scan.colors.resize(kept);
  std::size_t tris = 0;
  for (const Triangle& t : scan.triangles) {
    const bool alive = t[0] < n && t[1] < n && t[2] < n && remap[t[0]] != kGone &&
                       remap[t[1]] != kGone && remap[t[2]] != kGone;
    if (alive) scan.triangles[tris++] = {remap[t[0]], remap[t[1]], remap[t[2]]};
  }
  scan.triangles.resize(tris);
  return n - kept;
}

std::size_t remove_spikes(Scan& scan, const SpikeSettings& settings) {
  if (settings.k < 3) {
    throw Error(ErrorKind::kUsage,
                "spike removal needs k >= 3 neighbours, got " + std::to_string(settings.k));
  }
  if (!(settings.max_offset_mm > 0) || !std::isfinite(settings.max_offset_mm)) {
    throw Error(ErrorKind::kUsage, "spike removal needs a positive, finite max offset");
  }
  const std::size_t n = scan.points.size();
  if (n < 4) return 0;  // no point has 3 others to fit a plane to
  const std::size_t k = std::min(n - 1, static_cast<std::size_t>(settings.k));
  const KdTree tree(scan.points);
  std::vector<char> keep(n, 1);
  const auto count = static_cast<std::int64_t>(n);
#pragma omp parallel
  {
    std::vector<std::uint32_t> idx, nb;
    std::vector<float> d2;
    std::vector<char> inliers;
#pragma omp for schedule(static)
    for (std::int64_t i = 0; i < count; ++i) {
      const auto u = static_cast<std::size_t>(i);
      neighbours_without(tree, scan.points, u, k, idx, d2, nb, nullptr);
      const std::optional<Plane> plane =
          robust_plane(scan.points, nb, 0.5f * settings.max_offset_mm, inliers);
      if (plane && plane->distance(scan.points[u]) > settings.max_offset_mm) keep[u] = 0;
    }
  }
  return keep_points(scan, keep);
}

std::size_t remove_statistical_outliers(Scan& scan, const OutlierSettings& settings) {
  if (settings.k < 1) {
    throw Error(ErrorKind::kUsage,
                "outlier removal needs k >= 1 neighbours, got " + std::to_string(settings.k));
  }
  if (!std::isfinite(settings.std_ratio)) {
    throw Error(ErrorKind::kUsage, "outlier removal needs a finite std ratio");
  }
  const std::size_t n = scan.points.size();
  if (n < 2) return 0;
  const std::size_t k = std::min(n - 1, static_cast<std::size_t>(settings.k));
  const KdTree tree(scan.points);
  std::vector<double> mean_distance(n);
  const auto count = static_cast<std::int64_t>(n);
#pragma omp parallel
  {
    std::vector<std::uint32_t> idx, nb;
    std::vector<float> d2, nb_d2;
#pragma omp for schedule(static)
    for (std::int64_t i = 0; i < count; ++i) {
      const auto u = static_cast<std::size_t>(i);
      neighbours_without(tree, scan.points, u, k, idx, d2, nb, &nb_d2);
      double sum = 0;
      for (const float d : nb_d2) sum += std::sqrt(static_cast<double>(d));
      mean_distance[u] = nb_d2.empty() ? 0.0 : sum / static_cast<double>(nb_d2.size());
    }
  }
  // PCL's StatisticalOutlierRemoval: mean and sample standard deviation over the scan.
  double sum = 0;
  for (const double d : mean_distance) sum += d;
  const double mean = sum / static_cast<double>(n);
  double sum_sq = 0;
  for (const double d : mean_distance) sum_sq += (d - mean) * (d - mean);
  const double sd = std::sqrt(sum_sq / static_cast<double>(n - 1));
  // The slack keeps a perfectly regular scan (every distance equal, sd 0) whole despite rounding.
  const double threshold = mean + settings.std_ratio * sd + 1e-9 * mean;
  std::vector<char> keep(n);
  for (std::size_t i = 0; i < n; ++i) keep[i] = mean_distance[i] <= threshold;
  return keep_points(scan, keep);
}

}  // namespace mpuface
