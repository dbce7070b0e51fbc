// Evaluation of MPU implicits: the partition-of-unity blend f = sum w_i Q_i / sum w_i of the
// local fits (Ohtake et al. 2003; spec docs/design/mpu-implicits.md 1.3), its analytic
// gradient and Hessian (spec 1.3) and the level cap of the multi-level reconstructions
// (spec 2). Read-only on the flattened tree, hence thread-safe.
#include <cmath>

#include "mpu/mpu_fits.hpp"

namespace mpuface {

namespace {

// Spec 1.3 weight omega = b(3d / 2R) with the unexpanded R, and its derivatives in d: omega,
// omega' / d and omega'' at distance d from a cell of radius R (t = 3d / 2R).
struct Weight {
  double t, omega, dw_over_d, d2w;
};

inline Weight blend_weight(double d, double rad) {
  Weight w;
  w.t = 1.5 * d / rad;
  const double t = w.t;
  if (t < 0.5) {
    w.omega = 0.75 - t * t;
    w.dw_over_d = -4.5 / (rad * rad);  // grad omega = -(9 / 2R^2)(x - c)
    w.d2w = w.dw_over_d;
  } else {
    w.omega = 0.5 * (1.5 - t) * (1.5 - t);
    w.dw_over_d = -(1.5 - t) * 1.5 / (rad * d);  // grad omega = -(3/2R)(3/2 - t)(x - c)/d
    w.d2w = 2.25 / (rad * rad);                  // omega'' = 9 / 4R^2
  }
  return w;
}

}  // namespace

template <bool kHessian>
ImplicitEval MpuImplicit::evaluate_impl(const Eigen::Vector3d& x, int level_cap) const {
  ImplicitEval out;
  if (nodes_.empty()) return out;
  double a = 0, w = 0;  // A = sum omega_i Q_i, W = sum omega_i
  Eigen::Vector3d ga = Eigen::Vector3d::Zero(), gw = Eigen::Vector3d::Zero();
  Eigen::Matrix3d ha = Eigen::Matrix3d::Zero(), hw = Eigen::Matrix3d::Zero();
  // A child is offset by sqrt(3) s/2 = R / (4 alpha) from its parent and has half its radius.
  const double reach = 0.5 + 0.25 / settings_.alpha;
  const double reach2 = reach * reach;
  // Depth-first traversal from the root over cells whose ball holds x (spec 1.3: cells with
  // |x - c| >= R have omega = 0 and are skipped), each with its squared distance. At most 8
  // entries per level are pending.
  struct Entry {
    std::int32_t cell;
    double d2;
  };
  Entry stack[8 * 32];
  int top = 0;
  {
    const double d2 = (x - nodes_[0].center).squaredNorm();
    if (d2 < nodes_[0].radius * nodes_[0].radius) stack[top++] = {0, d2};
  }
  while (top > 0) {
    const auto [i, d2] = stack[--top];
    const EvalNode& nd = nodes_[static_cast<std::size_t>(i)];
    const double rad = nd.radius;
    // Spec 2: a cell contributes if (eps_c <= eps and level <= cap) or level == cap; a rejected
    // cell below the cap passes x on to those of its children whose ball holds x (a leaf
    // always contributes).
    if (!nd.fine && nd.level < level_cap) {
      // A child's ball lies within reach = |c_child - c| + R/2 of c (reach_factor x R).
      if (d2 >= reach2 * rad * rad) continue;
      const EvalNode* kids = &nodes_[static_cast<std::size_t>(nd.first_child)];
      const double kr2 = kids[0].radius * kids[0].radius;
      double kd2[8];
      for (int c = 0; c < 8; ++c) kd2[c] = (x - kids[c].center).squaredNorm();
      for (int c = 7; c >= 0; --c) {
        stack[top] = {nd.first_child + c, kd2[c]};
        top += kd2[c] < kr2;
      }
      continue;
    }
    const Eigen::Vector3d r = x - nd.center;
    const Weight wt = blend_weight(std::sqrt(d2), rad);
    const double t = wt.t, omega = wt.omega, dw_over_d = wt.dw_over_d, d2w = wt.d2w;
    const MpuCell& cell = cells_[static_cast<std::size_t>(i)];
    const mpu::Quadric& q = nd.piecewise ? mpu::active_quadric(cell, x) : cell.q;
    const double qv = mpu::quadric_value(q, x);
    const Eigen::Vector3d gq = mpu::quadric_gradient(q, x);
    const Eigen::Vector3d gomega = dw_over_d * r;
    a += omega * qv;
    w += omega;
    ga += qv * gomega + omega * gq;
    gw += gomega;
    if constexpr (kHessian) {
      // grad^2 omega = omega'' rr^T + (omega'/d)(I - rr^T) (r unit); the inner piece is
      // -(9/2R^2) I exactly, also at d = 0.
      Eigen::Matrix3d homega = dw_over_d * Eigen::Matrix3d::Identity();
      if (t >= 0.5) homega += (d2w - dw_over_d) / d2 * (r * r.transpose());
      // grad^2 A += Q grad^2 omega + grad omega grad Q^T + grad Q grad omega^T + omega grad^2 Q
      const Eigen::Matrix3d cross = gomega * gq.transpose();
      ha += qv * homega + cross + cross.transpose() + omega * mpu::quadric_hessian(q);
      hw += homega;
    }
  }
  if (!(w > 0)) return out;  // outside every support: not covered
  out.covered = true;
  out.value = a / w;
  // Spec 1.3: grad f = (grad A - f grad W) / W.
  out.gradient = (ga - out.value * gw) / w;
  if constexpr (kHessian) {
    // Spec 1.3: grad^2 f = (grad^2 A - grad f grad W^T - grad W grad f^T - f grad^2 W) / W.
    const Eigen::Matrix3d cross = out.gradient * gw.transpose();
    out.hessian = (ha - cross - cross.transpose() - out.value * hw) / w;
  }
  return out;
}

ImplicitEval MpuImplicit::evaluate(const Eigen::Vector3d& x, bool hessian) const {
  return evaluate_level(x, settings_.max_level, hessian);
}

ImplicitEval MpuImplicit::evaluate_level(const Eigen::Vector3d& x, int level_cap,
                                         bool hessian) const {
  const int cap = level_cap < 0 ? 0 : level_cap;
  return hessian ? evaluate_impl<true>(x, cap) : evaluate_impl<false>(x, cap);
}

}  // namespace mpuface
