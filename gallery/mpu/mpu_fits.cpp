// Local fits of one MPU cell: bivariate quadratic, general quadric with auxiliary points, plane
// fallback (Ohtake et al. 2003, local shape functions; docs/design/mpu-implicits.md 1.2).
#include "mpu/mpu_fits.hpp"

#include <cmath>
#include <limits>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

namespace mpuface::mpu {

namespace {

// Solves the symmetric normal equations a x = b (upper triangle of `a` filled) as the SVD
// pseudo-inverse of the design matrix would, with singular values below sv_cutoff * sigma_max
// dropped (spec 1.1 "SVD relative cutoff"): eigenvalues of a are sigma^2. Well-conditioned
// systems take a Cholesky fast path: every Cholesky pivot L_ii^2 is >= lambda_min, so a small
// pivot (against the largest diagonal entry, with a safety margin) sends the system to the
// eigen-decomposition.
template <int N>
Eigen::Matrix<double, N, 1> solve_normal(Eigen::Matrix<double, N, N>& a,
                                         const Eigen::Matrix<double, N, 1>& b, double sv_cutoff) {
  a.template triangularView<Eigen::StrictlyLower>() = a.transpose();
  const double cut2 = sv_cutoff * sv_cutoff;
  const Eigen::LLT<Eigen::Matrix<double, N, N>> llt(a);
  if (llt.info() == Eigen::Success) {
    const double pivot = llt.matrixLLT().diagonal().cwiseAbs2().minCoeff();
    if (pivot > 1e4 * cut2 * a.diagonal().maxCoeff()) return llt.solve(b);
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, N, N>> es(a);
  const auto& ev = es.eigenvalues();
  const double lmax = ev.cwiseAbs().maxCoeff();
  Eigen::Matrix<double, N, 1> y = es.eigenvectors().transpose() * b;
  for (int i = 0; i < N; ++i) y[i] = (lmax > 0 && ev[i] > cut2 * lmax) ? y[i] / ev[i] : 0.0;
  return es.eigenvectors() * y;
}

template <int N>
void add_row(Eigen::Matrix<double, N, N>& a, Eigen::Matrix<double, N, 1>& b, const double* r,
             double w2, double rhs) {
  for (int i = 0; i < N; ++i) {
    const double wr = w2 * r[i];
    for (int j = i; j < N; ++j) a(i, j) += wr * r[j];
    b[i] += wr * rhs;
  }
}

// Any unit vector orthogonal to n, and its completion to a right-handed frame (t1, t2, n).
void tangent_frame(const Eigen::Vector3d& n, Eigen::Vector3d& t1, Eigen::Vector3d& t2) {
  const Eigen::Vector3d axis =
      std::abs(n.x()) < 0.6
          ? Eigen::Vector3d::UnitX()
          : (std::abs(n.y()) < 0.6 ? Eigen::Vector3d::UnitY() : Eigen::Vector3d::UnitZ());
  t1 = axis.cross(n).normalized();
  t2 = n.cross(t1);
}

// General 3D quadric (Ohtake et al. 2003; spec 1.2): minimise sum w_i^2 Q(p_i)^2 / sum w_i
// + sum_j (1/9)^2 (Q(q_j) - d_j)^2 over the 9 auxiliary points q_j (cube corners + centre),
// each with d_j the mean of n_k.(q_j - p_k) over its 6 nearest samples, and dropped unless those
// 6 values share one sign. False when every auxiliary point was dropped.
bool fit_general(const PointSet& set, const CellSupport& sp, const double* w, Quadric& out) {
  const double scale = sp.radius1;  // local coordinates y = (x - c) / R1 for conditioning
  Eigen::Matrix<double, 10, 10> a = Eigen::Matrix<double, 10, 10>::Zero();
  Eigen::Matrix<double, 10, 1> b = Eigen::Matrix<double, 10, 1>::Zero();
  auto basis = [&](const Eigen::Vector3d& x, double* r) {
    const Eigen::Vector3d y = (x - sp.center) / scale;
    r[0] = 1, r[1] = y.x(), r[2] = y.y(), r[3] = y.z();
    r[4] = y.x() * y.x(), r[5] = y.y() * y.y(), r[6] = y.z() * y.z();
    r[7] = y.x() * y.y(), r[8] = y.y() * y.z(), r[9] = y.z() * y.x();
  };
  int aux = 0;
  double r[10];
  for (int j = 0; j < 9; ++j) {
    const Eigen::Vector3d q =
        j == 8 ? sp.center
               : Eigen::Vector3d(sp.center + sp.half_edge * Eigen::Vector3d((j & 1) ? 1 : -1,
                                                                            (j & 2) ? 1 : -1,
                                                                            (j & 4) ? 1 : -1));
    std::uint32_t nn[6];
    const int found = set.index.nearest(q, 6, nn);
    if (found < 6) continue;
    double d = 0;
    int positive = 0, negative = 0;
    for (int k = 0; k < 6; ++k) {
      const double dk = set.normals[nn[k]].dot(q - set.points[nn[k]]);
      positive += dk > 0, negative += dk < 0;
      d += dk / 6;
    }
    if (positive != 6 && negative != 6) continue;  // inconsistent: drop q_j
    basis(q, r);
    add_row<10>(a, b, r, 1.0 / 81.0, d);
    ++aux;
  }
  if (aux == 0) return false;
  double wsum = 0;
  for (std::size_t i = 0; i < sp.count; ++i) wsum += w[i];
  for (std::size_t i = 0; i < sp.count; ++i) {
    basis(set.points[sp.idx[i]], r);
    add_row<10>(a, b, r, w[i] * w[i] / wsum, 0.0);
  }
  const Eigen::Matrix<double, 10, 1> c = solve_normal<10>(a, b, 1e-7);
  Eigen::Matrix3d m;
  m << c[4], c[7] / 2, c[9] / 2, c[7] / 2, c[5], c[8] / 2, c[9] / 2, c[8] / 2, c[6];
  out = quadric_from_local(c[0], c.segment<3>(1) / scale, m / (scale * scale), sp.center);
  return true;
}

}  // namespace

Quadric quadric_from_local(double c0, const Eigen::Vector3d& g, const Eigen::Matrix3d& m,
                           const Eigen::Vector3d& o) {
  // c0 + g.(x - o) + (x - o)^T M (x - o) = [c0 - g.o + o^T M o] + (g - 2 M o).x + x^T M x.
  const Eigen::Vector3d mo = m * o;
  const Eigen::Vector3d lin = g - 2 * mo;
  Quadric q;
  q[0] = c0 - g.dot(o) + o.dot(mo);
  q[1] = lin.x(), q[2] = lin.y(), q[3] = lin.z();
  q[4] = m(0, 0), q[5] = m(1, 1), q[6] = m(2, 2);
  q[7] = 2 * m(0, 1), q[8] = 2 * m(1, 2), q[9] = 2 * m(0, 2);
  return q;
}

Quadric plane_quadric(const Eigen::Vector3d& o, const Eigen::Vector3d& n) {
  return {-n.dot(o), n.x(), n.y(), n.z(), 0, 0, 0, 0, 0, 0};
}

WeightedFrame weighted_frame(const PointSet& set, const std::uint32_t* idx, std::size_t count,
                             const double* w) {
  WeightedFrame f;
  for (std::size_t i = 0; i < count; ++i) {
    f.mean += w[i] * set.points[idx[i]];
    f.normal_sum += w[i] * set.normals[idx[i]];
    f.weight += w[i];
  }
  if (f.weight > 0) f.mean /= f.weight;
  return f;
}

// Bivariate quadratic in local coordinates (Ohtake et al. 2003; spec 1.2): in the frame (t1, t2, n)
// at o, fit h = c0 + c1 u + c2 v + c3 u^2 + c4 uv + c5 v^2 by least squares with the weight in both
// the design row and the right-hand side (effective weight w^2); Q = h - poly(u, v).
Quadric fit_bivariate(const PointSet& set, const std::uint32_t* idx, std::size_t count,
                      const double* w, const Eigen::Vector3d& o, const Eigen::Vector3d& n,
                      double scale, bool* flipped) {
  Eigen::Vector3d t1, t2;
  tangent_frame(n, t1, t2);
  const double inv = 1.0 / scale;  // u, v in units of R1 for conditioning; h stays in mm
  // The normal matrix of the rows (1, u, v, u^2, uv, v^2) holds the 15 weighted moments mo =
  // sum w^2 u^i v^j, i + j <= 4; the right-hand side sum w^2 h (1, u, v, u^2, uv, v^2).
  double mo[15] = {}, hb[6] = {};
  const Eigen::Vector3d t1s = t1 * inv, t2s = t2 * inv;
  double lowest = 1;  // min n_i.n
  for (std::size_t i = 0; i < count; ++i) {
    if (flipped != nullptr) lowest = std::min(lowest, set.normals[idx[i]].dot(n));
    const Eigen::Vector3d y = set.points[idx[i]] - o;
    const double u = t1s.dot(y), v = t2s.dot(y), h = n.dot(y), ww = w[i] * w[i];
    const double uu = u * u, uv = u * v, vv = v * v;
    const double wu = ww * u, wv = ww * v, wuu = ww * uu, wuv = ww * uv, wvv = ww * vv;
    mo[0] += ww, mo[1] += wu, mo[2] += wv, mo[3] += wuu, mo[4] += wuv, mo[5] += wvv;
    mo[6] += wuu * u, mo[7] += wuu * v, mo[8] += wvv * u, mo[9] += wvv * v;
    mo[10] += wuu * uu, mo[11] += wuu * uv, mo[12] += wuu * vv, mo[13] += wvv * uv;
    mo[14] += wvv * vv;
    hb[0] += ww * h, hb[1] += wu * h, hb[2] += wv * h, hb[3] += wuu * h, hb[4] += wuv * h;
    hb[5] += wvv * h;
  }
  if (flipped != nullptr && (*flipped = lowest < 0)) return {};
  // Moment index of u^i v^j in mo[] for the products of the row monomials.
  Eigen::Matrix<double, 6, 6> a;
  a << mo[0], mo[1], mo[2], mo[3], mo[4], mo[5],    //
      mo[1], mo[3], mo[4], mo[6], mo[7], mo[8],     //
      mo[2], mo[4], mo[5], mo[7], mo[8], mo[9],     //
      mo[3], mo[6], mo[7], mo[10], mo[11], mo[12],  //
      mo[4], mo[7], mo[8], mo[11], mo[12], mo[13],  //
      mo[5], mo[8], mo[9], mo[12], mo[13], mo[14];
  const Eigen::Matrix<double, 6, 1> b(hb);
  const Eigen::Matrix<double, 6, 1> c = solve_normal<6>(a, b, 1e-5);
  const double i2 = inv * inv;
  const Eigen::Vector3d g = n - c[1] * inv * t1 - c[2] * inv * t2;
  const Eigen::Matrix3d m = -(c[3] * i2 * t1 * t1.transpose() +
                              0.5 * c[4] * i2 * (t1 * t2.transpose() + t2 * t1.transpose()) +
                              c[5] * i2 * t2 * t2.transpose());
  return quadric_from_local(-c[0], g, m, o);
}

Quadric fit_plane(const PointSet& set, const std::uint32_t* idx, std::size_t count,
                  const double* w) {
  const WeightedFrame f = weighted_frame(set, idx, count, w);
  const double nlen = f.normal_sum.norm();
  if (nlen > 1e-6 * f.weight) return plane_quadric(f.mean, f.normal_sum / nlen);
  // Spec 1.4 "null-fit crash": the normals cancel; use the weighted covariance's normal.
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < count; ++i) {
    const Eigen::Vector3d y = set.points[idx[i]] - f.mean;
    cov += w[i] * y * y.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  Eigen::Vector3d n = es.eigenvectors().col(0);
  std::uint32_t nearest = idx[0];
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < count; ++i) {
    const double d2 = (set.points[idx[i]] - f.mean).squaredNorm();
    if (d2 < best) best = d2, nearest = idx[i];
  }
  if (n.dot(set.normals[nearest]) < 0) n = -n;
  return plane_quadric(f.mean, n);
}

void fit_cell(const PointSet& set, const CellSupport& sp, const MpuSettings& settings,
              FitScratch& scratch, MpuCell& cell) {
  cell.pieces = 1;
  cell.kind = FitKind::kPlane;
  if (sp.count == 0) {  // growth capped on an empty ball: the nearest sample's tangent plane
    std::uint32_t i = 0;
    set.index.nearest(sp.center, 1, &i);
    cell.q = plane_quadric(set.points[i], set.normals[i]);
    return;
  }
  // Spec 1.2 step 2: w_i = b(3 |p_i - c| / 2 R1) (the blending weight of spec 1.3, with the grown
  // radius).
  auto& w = scratch.w;
  w.resize(sp.count);
  WeightedFrame f;  // weights, weighted mean and normal sum in one pass
  const double t_scale = 1.5 / sp.radius1;
  for (std::size_t i = 0; i < sp.count; ++i) {
    const Eigen::Vector3d& p = set.points[sp.idx[i]];
    w[i] = bspline(t_scale * (p - sp.center).norm());
    f.mean += w[i] * p;
    f.normal_sum += w[i] * set.normals[sp.idx[i]];
    f.weight += w[i];
  }
  if (!(f.weight > 0)) {  // every point on the ball's surface: uniform weights
    std::fill(w.begin(), w.end(), 1.0);
    f = weighted_frame(set, sp.idx, sp.count, w.data());
  } else {
    f.mean /= f.weight;
  }
  if (sp.capped) {
    cell.q = fit_plane(set, sp.idx, sp.count, w.data());
    return;
  }
  const double nlen = f.normal_sum.norm();
  if (!(nlen > 1e-6 * f.weight)) {  // spec 1.4: the weighted normals cancel
    cell.q = fit_plane(set, sp.idx, sp.count, w.data());
    return;
  }
  const Eigen::Vector3d nbar = f.normal_sum / nlen;
  // Spec 1.2 step 3: the fit choice.
  if (settings.sharp && sp.count <= 2 * static_cast<std::size_t>(settings.n_min)) {
    if (fit_sharp(set, sp, settings, f.mean, nbar, scratch, cell)) return;
  } else {
    bool flipped = false;  // some normal more than 90 degrees from nbar (found in the same pass)
    cell.kind = FitKind::kBivariate;
    cell.q = fit_bivariate(set, sp.idx, sp.count, w.data(), f.mean, nbar, sp.radius1, &flipped);
    if (!flipped) return;
  }
  cell.kind = FitKind::kGeneralQuadric;
  if (fit_general(set, sp, w.data(), cell.q)) return;
  cell.kind = FitKind::kBivariate;  // no consistent auxiliary point: the quadric is undetermined
  cell.q = fit_bivariate(set, sp.idx, sp.count, w.data(), f.mean, nbar, sp.radius1);
}

double cell_error(const PointSet& set, const CellSupport& sp, const MpuCell& cell) {
  const double r2 = sp.radius * sp.radius;
  double best_v2 = 0, best_g2 = 1;  // the largest v^2 / g^2 so far, compared without division
  for (std::size_t i = 0; i < sp.count; ++i) {
    const Eigen::Vector3d& p = set.points[sp.idx[i]];
    if ((p - sp.center).squaredNorm() > r2) continue;  // only within the unexpanded R
    const Quadric& q = active_quadric(cell, p);
    const double v = quadric_value(q, p);
    const double g2 = quadric_gradient(q, p).squaredNorm();
    if (v * v * best_g2 > best_v2 * g2) best_v2 = v * v, best_g2 = g2;
  }
  if (best_v2 == 0) return 0.0;
  return best_g2 > 0 ? std::sqrt(best_v2 / best_g2) : std::numeric_limits<double>::infinity();
}

}  // namespace mpuface::mpu
