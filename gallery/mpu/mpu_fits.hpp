// Internal to gallery/mpu: the local fits of one MPU cell and the quadric / B-spline helpers
// shared by the builder and the evaluator (Ohtake et al., SIGGRAPH 2003). "Spec" sections are
// those of docs/design/mpu-implicits.md.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "mpu/mpu_implicit.hpp"

namespace mpuface::mpu {

using Quadric = std::array<double, 10>;  // the MpuCell::q layout

// Quadratic B-spline b(t) of the MPU weights (spec 1.3): 3/4 - t^2 on [0, 1/2),
// (3/2 - t)^2 / 2 on [1/2, 3/2), 0 beyond.
inline double bspline(double t) {
  const double o = 1.5 - std::min(t, 1.5);  // branch-free: t is unpredictable in a cell's loop
  return t < 0.5 ? 0.75 - t * t : 0.5 * o * o;
}

inline double quadric_value(const Quadric& q, const Eigen::Vector3d& p) {
  const double x = p.x(), y = p.y(), z = p.z();
  return q[0] + q[1] * x + q[2] * y + q[3] * z + q[4] * x * x + q[5] * y * y + q[6] * z * z +
         q[7] * x * y + q[8] * y * z + q[9] * z * x;
}

inline Eigen::Vector3d quadric_gradient(const Quadric& q, const Eigen::Vector3d& p) {
  const double x = p.x(), y = p.y(), z = p.z();
  return {q[1] + 2 * q[4] * x + q[7] * y + q[9] * z, q[2] + 2 * q[5] * y + q[7] * x + q[8] * z,
          q[3] + 2 * q[6] * z + q[8] * y + q[9] * x};
}

// Spec 1.2 (general quadric): [[2cxx, cxy, czx], [cxy, 2cyy, cyz], [czx, cyz, 2czz]].
inline Eigen::Matrix3d quadric_hessian(const Quadric& q) {
  Eigen::Matrix3d h;
  h << 2 * q[4], q[7], q[9], q[7], 2 * q[5], q[8], q[9], q[8], 2 * q[6];
  return h;
}

// The quadric c0 + g.y + y^T M y in y = x - origin, rewritten in global x (M symmetric).
Quadric quadric_from_local(double c0, const Eigen::Vector3d& g, const Eigen::Matrix3d& m,
                           const Eigen::Vector3d& origin);

// Q > 0 on the normal side: n.(x - o).
Quadric plane_quadric(const Eigen::Vector3d& o, const Eigen::Vector3d& n);

// Which quadric of a cell is active at x: -1 (cell.q) for single fits; for edge/corner fits the
// piece that gives the max (convex) or min (concave), spec 1.2 "Edge".
inline int active_piece(const MpuCell& cell, const Eigen::Vector3d& x) {
  if (cell.pieces <= 1) return -1;
  int best = 0;
  double best_v = quadric_value(cell.piece_q[0], x);
  for (int i = 1; i < cell.pieces; ++i) {
    const double v = quadric_value(cell.piece_q[i], x);
    if (cell.piece_max ? v > best_v : v < best_v) best = i, best_v = v;
  }
  return best;
}
inline const Quadric& active_quadric(const MpuCell& cell, const Eigen::Vector3d& x) {
  const int piece = active_piece(cell, x);
  return piece < 0 ? cell.q : cell.piece_q[piece];
}

// Nearest-sample queries for the auxiliary points of the general quadric.
class NeighbourIndex {
 public:
  virtual ~NeighbourIndex() = default;
  // The k nearest samples of q (k <= 8), nearest first; returns how many were found.
  virtual int nearest(const Eigen::Vector3d& q, int k, std::uint32_t* indices) const = 0;
};

struct PointSet {
  const std::vector<Eigen::Vector3d>& points;
  const std::vector<Eigen::Vector3d>& normals;  // unit
  const NeighbourIndex& index;
};

// One cell's support (spec 1.2 step 1): the points within the grown radius R1.
struct CellSupport {
  Eigen::Vector3d center;
  double half_edge = 0;
  double radius = 0;   // unexpanded R
  double radius1 = 0;  // grown R1 (fitting only)
  const std::uint32_t* idx = nullptr;
  std::size_t count = 0;
  bool capped = false;  // growth hit max_growth_steps: plane fit on what there is
};

struct FitScratch {
  std::vector<double> w;                           // b(3|p - c| / 2R1), one per support point
  std::array<std::vector<std::uint32_t>, 3> part;  // sharp fits: the points of each piece
  std::array<std::vector<double>, 3> part_w;
};

// Spec 1.2 steps 2-3: fills cell.kind, q and (sharp) pieces, piece_max, piece_q.
void fit_cell(const PointSet& set, const CellSupport& support, const MpuSettings& settings,
              FitScratch& scratch, MpuCell& cell);

// Spec 1.2 step 4: max |Q|/|grad Q| over the support points within the unexpanded R (0: none).
double cell_error(const PointSet& set, const CellSupport& support, const MpuCell& cell);

// Pieces shared with the sharp fits (mpu_sharp.cpp).
struct WeightedFrame {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal_sum = Eigen::Vector3d::Zero();  // sum w n (not normalised)
  double weight = 0;
};
WeightedFrame weighted_frame(const PointSet& set, const std::uint32_t* idx, std::size_t count,
                             const double* w);
// With `flipped`: sets it when some n_i.n < 0 (then the fit is skipped and {} returned).
Quadric fit_bivariate(const PointSet& set, const std::uint32_t* idx, std::size_t count,
                      const double* w, const Eigen::Vector3d& o, const Eigen::Vector3d& n,
                      double scale, bool* flipped = nullptr);
// Plane through the weighted mean, normal from the weighted normals or, where they cancel,
// from the weighted covariance (oriented by the nearest sample's normal).
Quadric fit_plane(const PointSet& set, const std::uint32_t* idx, std::size_t count,
                  const double* w);
// Edge / corner fits (spec 1.2, sharp on and <= 2 N_min points). False: use the general quadric.
bool fit_sharp(const PointSet& set, const CellSupport& support, const MpuSettings& settings,
               const Eigen::Vector3d& o, const Eigen::Vector3d& nbar, FitScratch& scratch,
               MpuCell& cell);

}  // namespace mpuface::mpu
