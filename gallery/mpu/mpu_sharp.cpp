// Piecewise quadric fits for sharp features (Ohtake et al. 2003, piecewise quadrics for sharp
// features, after Kobbelt et al. 2001; docs/design/mpu-implicits.md 1.2 "Edge"). Used only
// with MpuSettings::sharp, which is off for faces (spec 1.2: noisy normals would make false
// creases).
#include <cmath>

#include <Eigen/Geometry>

#include "mpu/mpu_fits.hpp"

namespace mpuface::mpu {

namespace {

constexpr double kEdgeT = 0.9;    // spec 1.1: min n_i.n_j below this: edge or corner
constexpr double kCornerT = 0.7;  // max |e.n_k| at or above this: corner

// Convex when each piece's points lie behind the other piece's tangent plane: then the solid is
// the intersection of the pieces' insides, i.e. f = max(Q_a, Q_b) (spec 1.2 "Edge").
bool convex_pair(const WeightedFrame& a, const Eigen::Vector3d& na, const WeightedFrame& b,
                 const Eigen::Vector3d& nb) {
  return (b.mean - a.mean).dot(na) + (a.mean - b.mean).dot(nb) < 0;
}

}  // namespace

bool fit_sharp(const PointSet& set, const CellSupport& sp, const MpuSettings& settings,
               const Eigen::Vector3d& o, const Eigen::Vector3d& nbar, FitScratch& scratch,
               MpuCell& cell) {
  (void)settings;
  const double* w = scratch.w.data();
  // The most different pair of normals: an O(n^2) search over <= 2 N_min points.
  double lowest = 2;
  std::size_t bi = 0, bj = 0;
  for (std::size_t i = 0; i < sp.count; ++i)
    for (std::size_t j = i + 1; j < sp.count; ++j) {
      const double d = set.normals[sp.idx[i]].dot(set.normals[sp.idx[j]]);
      if (d < lowest) lowest = d, bi = i, bj = j;
    }
  if (lowest >= kEdgeT) {
    cell.kind = FitKind::kBivariate;
    cell.q = fit_bivariate(set, sp.idx, sp.count, w, o, nbar, sp.radius1);
    return true;
  }
  Eigen::Vector3d dirs[3] = {set.normals[sp.idx[bi]], set.normals[sp.idx[bj]],
                             Eigen::Vector3d::Zero()};
  Eigen::Vector3d e = dirs[0].cross(dirs[1]);
  if (e.norm() < 1e-9) return false;  // opposite normals: a thin sheet, not an edge
  e.normalize();
  double emax = 0;
  for (std::size_t k = 0; k < sp.count; ++k) {
    const double d = std::abs(e.dot(set.normals[sp.idx[k]]));
    if (d > emax) emax = d, dirs[2] = set.normals[sp.idx[k]];
  }
  const int pieces = emax < kCornerT ? 2 : 3;
  // Split the points by the closest of the piece directions.
  for (int p = 0; p < 3; ++p) scratch.part[p].clear(), scratch.part_w[p].clear();
  for (std::size_t k = 0; k < sp.count; ++k) {
    const Eigen::Vector3d& n = set.normals[sp.idx[k]];
    int best = 0;
    for (int p = 1; p < pieces; ++p)
      if (n.dot(dirs[p]) > n.dot(dirs[best])) best = p;
    scratch.part[best].push_back(sp.idx[k]);
    scratch.part_w[best].push_back(w[k]);
  }
  WeightedFrame frames[3];
  Eigen::Vector3d normals[3];
  for (int p = 0; p < pieces; ++p) {
    const auto& idx = scratch.part[p];
    const auto& pw = scratch.part_w[p];
    if (idx.empty()) return false;
    frames[p] = weighted_frame(set, idx.data(), idx.size(), pw.data());
    const double len = frames[p].normal_sum.norm();
    if (!(frames[p].weight > 0) || !(len > 1e-6 * frames[p].weight)) return false;
    normals[p] = frames[p].normal_sum / len;
    // A piece of fewer than 6 points is a plane (spec 1.2 "Edge").
    cell.piece_q[p] = idx.size() < 6 ? plane_quadric(frames[p].mean, normals[p])
                                     : fit_bivariate(set, idx.data(), idx.size(), pw.data(),
                                                     frames[p].mean, normals[p], sp.radius1);
  }
  const bool c01 = convex_pair(frames[0], normals[0], frames[1], normals[1]);
  if (pieces == 3) {
    const bool c02 = convex_pair(frames[0], normals[0], frames[2], normals[2]);
    const bool c12 = convex_pair(frames[1], normals[1], frames[2], normals[2]);
    if (c01 != c02 || c01 != c12) return false;  // mixed corner: the general quadric instead
  }
  cell.kind = pieces == 2 ? FitKind::kEdge : FitKind::kCorner;
  cell.pieces = static_cast<std::uint8_t>(pieces);
  cell.piece_max = c01;
  cell.q = cell.piece_q[0];
  return true;
}

}  // namespace mpuface::mpu
