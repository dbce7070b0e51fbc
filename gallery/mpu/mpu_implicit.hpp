// Multi-level Partition of Unity implicits (Ohtake, Belyaev, Alexa, Turk, Seidel, SIGGRAPH 2003),
// following docs/design/mpu-implicits.md: an adaptive octree of local quadric fits blended
// by quadratic B-spline weights. The tree is built fully, then flattened to arrays; evaluation is
// const and thread-safe. Every fit is kept, so a level cap gives the coarse reconstructions
// (L0, L1, L2 ...) without refitting.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <vector>

#include <Eigen/Core>

#include "mpu/implicit.hpp"

namespace mpuface {

struct MpuSettings {
  double epsilon_mm = 0.2;  // absolute error tolerance (mm): split while the cell error exceeds it
  int max_level = 8;        // L_max: cells at this depth are accepted whatever their error
  double alpha = 0.75;      // support radius R = alpha * cell diagonal
  int n_min = 15;           // grow R by lambda * R until the ball holds more than n_min points
  double lambda = 0.1;      // additive growth step, as a fraction of the unexpanded R
  int max_growth_steps = 200;    // bounded growth on tiny inputs (then the cell is a plane fit)
  double root_scale = 1.2;       // root cube edge = root_scale * largest bounding-box extent
  bool sharp = false;            // piecewise (edge/corner) fits; off for faces
  std::size_t min_points = 100;  // fewer points: Error(kUsage) "too few points"
};

enum class FitKind : std::uint8_t { kBivariate, kGeneralQuadric, kEdge, kCorner, kPlane };

// One octree cell, flattened. Children are 8 consecutive cells starting at first_child (-1 = none).
struct MpuCell {
  Eigen::Vector3d center;
  double half_edge = 0;
  double radius = 0;  // unexpanded support radius R (blending uses it)
  double error = 0;   // max |Q|/|grad Q| over the points within R
  int level = 0;
  std::int32_t first_child = -1;
  FitKind kind = FitKind::kPlane;
  // Global quadric Q(x) = c0 + c1 x + c2 y + c3 z + c4 x^2 + c5 y^2 + c6 z^2 + c7 xy + c8 yz
  // + c9 zx, for bivariate and general fits. Piecewise fits use pieces[].
  std::array<double, 10> q{};
  std::uint8_t pieces = 1;  // 1, or 2/3 for edge/corner fits (max/min of the pieces)
  bool piece_max = true;    // convex (max) or concave (min) combination
  std::array<std::array<double, 10>, 3> piece_q{};
};

struct MpuStats {
  std::size_t cells = 0, leaves = 0;
  std::array<std::size_t, 5> fits{};  // by FitKind
  int depth = 0;                      // deepest level
  double seconds = 0;
};

class MpuImplicit : public Implicit {
 public:
  // points and normals in mm (normals unit, oriented outwards/towards the sensor).
  static MpuImplicit fit(const std::vector<Eigen::Vector3f>& points,
                         const std::vector<Eigen::Vector3f>& normals,
                         const MpuSettings& settings = {});

  // Full-resolution evaluation (level cap = settings.max_level).
  ImplicitEval evaluate(const Eigen::Vector3d& x, bool hessian = false) const override;
  // A cell contributes if (error <= epsilon and level <= cap) or level == cap.
  ImplicitEval evaluate_level(const Eigen::Vector3d& x, int level_cap, bool hessian = false) const;

  const MpuSettings& settings() const { return settings_; }
  const std::vector<MpuCell>& cells() const { return cells_; }
  const MpuStats& stats() const { return stats_; }
  Eigen::Vector3d root_center() const {
    return cells_.empty() ? Eigen::Vector3d::Zero() : cells_[0].center;
  }
  double root_half_edge() const { return cells_.empty() ? 0.0 : cells_[0].half_edge; }

 private:
  // Compact copy of cells_ for the traversal (mpu_eval.cpp), filled once by the builder.
  struct EvalNode {
    Eigen::Vector3d center;
    double radius = 0;
    std::int32_t first_child = -1;
    std::int16_t level = 0;
    std::uint8_t fine = 0;       // error <= epsilon, or a leaf: contributes at any cap >= level
    std::uint8_t piecewise = 0;  // edge/corner: evaluate through cells_
  };
  template <bool kHessian>
  ImplicitEval evaluate_impl(const Eigen::Vector3d& x, int level_cap) const;

  MpuSettings settings_;
  std::vector<MpuCell> cells_;  // cells_[0] is the root
  MpuStats stats_;
  std::vector<EvalNode> nodes_;  // parallel to cells_
  friend class MpuBuilder;
};

// A view of one level cap, usable wherever an Implicit is expected (e.g. curvature on L1).
class MpuLevel : public Implicit {
 public:
  MpuLevel(const MpuImplicit& mpu, int level_cap) : mpu_(mpu), cap_(level_cap) {}
  ImplicitEval evaluate(const Eigen::Vector3d& x, bool hessian = false) const override {
    return mpu_.evaluate_level(x, cap_, hessian);
  }

 private:
  const MpuImplicit& mpu_;
  int cap_;
};

}  // namespace mpuface
