// The shared ICP loop (icp.hpp): Hu & Liu's adaptive ICP (Sect. 2.3) with Ben Amor's
// tolerance-based rejection (ICPR 2006, Sect. 3), a point-to-plane Gauss-Newton step and Ben
// Amor's deviation statistics (mean, sd and histogram of the residual distances, Sect. 4).
//
// Determinism: the probe is cut into fixed blocks of kBlock points; each block's sums are
// accumulated in point order by one thread, and the blocks are summed in block order, so the
// result does not depend on the thread count or the schedule.
#include <algorithm>
#include <cmath>
#include <string>

#include <Eigen/Cholesky>

#include "mpuface/error.hpp"
#include "registration/icp.hpp"
#include "registration/score.hpp"

namespace mpuface {
namespace {

constexpr std::size_t kBlock = 256;

using Mat6 = Eigen::Matrix<double, 6, 6>;
using Vec6 = Eigen::Matrix<double, 6, 1>;

// The sums of one block (and, summed, of the whole probe).
struct Partial {
  Mat6 ata = Mat6::Zero();  // J^T J, upper triangle only
  Vec6 atr = Vec6::Zero();  // J^T r
  std::size_t inliers = 0;
  double sum_d2 = 0, sum_abs = 0;  // of the inlier distances d: sum d^2, sum |d|
  double sum_w = 0, sum_wd2 = 0;   // of the inliers' weights w and w d^2 (HeightWeighting)

  void add(const Partial& o) {
    ata += o.ata;
    atr += o.atr;
    inliers += o.inliers;
    sum_d2 += o.sum_d2;
    sum_abs += o.sum_abs;
    sum_w += o.sum_w;
    sum_wd2 += o.sum_wd2;
  }
};

struct Probe {
  const std::vector<Eigen::Vector3f>& points;
  const std::vector<Eigen::Vector3f>& normals;
  const CorrespondenceFn& correspond;
  const std::vector<double>& weights;  // per point; empty: all 1
};

// One pass over the probe at `pose` with tolerance `tol`: the normal equations of the
// point-to-plane step (when `solve_terms`) and the deviation statistics.
std::vector<Partial> evaluate(const Probe& probe, const Eigen::Isometry3d& pose, double tol,
                              bool solve_terms, std::vector<double>* abs_dist) {
  const std::size_t n = probe.points.size();
  const std::size_t blocks = (n + kBlock - 1) / kBlock;
  std::vector<Partial> partial(blocks);
  const Eigen::Matrix3d rot = pose.linear();
  const Eigen::Vector3d trans = pose.translation();
  const bool has_normals = !probe.normals.empty();
  const auto nblocks = static_cast<std::ptrdiff_t>(blocks);
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t b = 0; b < nblocks; ++b) {
    Partial acc;
    const std::size_t begin = static_cast<std::size_t>(b) * kBlock;
    const std::size_t end = std::min(n, begin + kBlock);
    for (std::size_t i = begin; i < end; ++i) {
      const Eigen::Vector3d p = rot * probe.points[i].cast<double>() + trans;
      const Eigen::Vector3d pn = has_normals
                                     ? Eigen::Vector3d(rot * probe.normals[i].cast<double>())
                                     : Eigen::Vector3d::Zero();
      const Correspondence c = probe.correspond(p, pn);
      const double d = std::abs(c.distance);
      if (abs_dist) (*abs_dist)[i] = -1;
      if (!c.valid || !(d <= tol)) continue;  // Ben Amor: reject |d| > T (and NaN)
      const double w = probe.weights.empty() ? 1.0 : probe.weights[i];
      if (solve_terms) {
        // Point-to-plane: r = (p - y) . n; a small motion p -> p + w x p + t changes it by
        // (p x n) . w + n . t, so J = [p x n, n] and the step solves J^T J delta = -J^T r.
        const double r = (p - c.target).dot(c.normal);
        Vec6 j;
        j.head<3>() = p.cross(c.normal);
        j.tail<3>() = c.normal;
        if (!std::isfinite(r) || !j.allFinite()) continue;
        for (int u = 0; u < 6; ++u) {
          for (int v = u; v < 6; ++v) acc.ata(u, v) += w * j[u] * j[v];
          acc.atr[u] += w * j[u] * r;
        }
      }
      ++acc.inliers;
      acc.sum_d2 += d * d;
      acc.sum_abs += d;
      acc.sum_w += w;
      acc.sum_wd2 += w * d * d;
      if (abs_dist) (*abs_dist)[i] = d;
    }
    partial[static_cast<std::size_t>(b)] = acc;
  }
  return partial;
}

Partial sum_blocks(const std::vector<Partial>& partial) {
  Partial total;
  for (const Partial& p : partial) total.add(p);  // fixed (block) order
  return total;
}

// The rigid motion of a step delta = (w, t): rotation by the angle |w| about w / |w|
// (Rodrigues, exactly orthonormal), then translation by t.
Eigen::Isometry3d step_motion(const Vec6& delta) {
  Eigen::Isometry3d m = Eigen::Isometry3d::Identity();
  const Eigen::Vector3d w = delta.head<3>();
  const double angle = w.norm();
  if (angle > 0) m.linear() = Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
  m.translation() = delta.tail<3>();
  return m;
}

// Solves the 6x6 normal equations. Where the data leave a motion unobservable (a plane turning
// about its normal or sliding in itself) J^T J is singular; a tiny ridge lambda I, relative to
// its trace, keeps the solve finite and sets the unobservable part of the step to ~0. At the
// fixed point J^T r = 0, so the ridge does not move the converged pose.
Vec6 solve_step(const Partial& total) {
  Mat6 a = total.ata.selfadjointView<Eigen::Upper>();
  const double lambda = 1e-9 * a.trace() / 6.0 + 1e-12;
  a.diagonal().array() += lambda;
  return a.ldlt().solve(-total.atr);
}

}  // namespace

double HeightWeighting::at(double y) const {
  if (!score && !alignment) return 1.0;
  const double span = high_mm - low_mm;
  if (!(span > 0)) return y >= high_mm ? 1.0 : min_weight;
  return std::clamp((y - low_mm) / span, std::min(min_weight, 1.0), 1.0);
}

const char* weighting_name(const HeightWeighting& w) {
  if (w.score && w.alignment) return "full";
  if (w.score) return "score";
  return w.alignment ? "alignment" : "off";
}

HeightWeighting weighting_from_name(const std::string& name, HeightWeighting base) {
  if (name == "off" || name == "score" || name == "full") {
    base.score = name != "off";
    base.alignment = name == "full";
    return base;
  }
  throw Error(ErrorKind::kUsage, "unknown weighting '" + name + "' (expected off, score or full)");
}

// Ben Amor's tolerance T_k: geometric from start to end over the schedule, then constant.
double tolerance_at(const IcpSettings& s, int k) {
  const int last = s.schedule_iterations - 1;
  if (last <= 0 || k >= last) return s.tolerance_end_mm;
  const double t = static_cast<double>(k) / last;
  if (s.tolerance_start_mm > 0 && s.tolerance_end_mm > 0) {
    return s.tolerance_start_mm * std::pow(s.tolerance_end_mm / s.tolerance_start_mm, t);
  }
  return s.tolerance_start_mm + (s.tolerance_end_mm - s.tolerance_start_mm) * t;
}

MatchResult run_icp(const std::vector<Eigen::Vector3f>& points,
                    const std::vector<Eigen::Vector3f>& normals, const CorrespondenceFn& correspond,
                    const Eigen::Isometry3d& initial, const IcpSettings& settings) {
  if (!normals.empty() && normals.size() != points.size()) {
    throw Error(ErrorKind::kUsage, "run_icp: " + std::to_string(normals.size()) + " normals for " +
                                       std::to_string(points.size()) + " points");
  }
  const HeightWeighting& hw = settings.weighting;
  std::vector<double> weights;  // the probe's point weights (empty: every point 1)
  double total_weight = static_cast<double>(points.size());
  if (hw.score || hw.alignment) {
    weights.resize(points.size());
    total_weight = 0;
    for (std::size_t i = 0; i < points.size(); ++i)
      total_weight += weights[i] = hw.at(points[i].y());
  }
  static const std::vector<double> kNone;
  // The alignment is weighted once the tolerance schedule has ended: the coarse iterations pull
  // on every point alike (the whole crop's basin), the fine ones on the expression-stable part.
  const Probe probe_plain{points, normals, correspond, kNone};
  const Probe align{points, normals, correspond, hw.alignment ? weights : kNone};
  const Probe probe{points, normals, correspond, weights};
  MatchResult result;
  result.pose = initial;
  for (int k = 0; k < settings.max_iterations; ++k) {
    const Partial total =
        sum_blocks(evaluate(k + 1 >= settings.schedule_iterations ? align : probe_plain,
                            result.pose, tolerance_at(settings, k), true, nullptr));
    if (total.inliers < std::max<std::size_t>(settings.min_inliers, 1)) break;
    const Vec6 delta = solve_step(total);
    if (!delta.allFinite()) break;
    // Compose the update on the left: the step was linearised about the moved points.
    result.pose = step_motion(delta) * result.pose;
    result.pose.linear() = Eigen::Quaterniond(result.pose.rotation()).normalized().matrix();
    result.iterations = k + 1;
    const bool schedule_done = k + 1 >= settings.schedule_iterations;
    if (schedule_done && delta.tail<3>().norm() < settings.min_translation_mm &&
        delta.head<3>().norm() < settings.min_rotation_rad) {
      result.converged = true;
      break;
    }
  }

  // Statistics at the final pose with the final tolerance (tolerance_end_mm, the same for every
  // match, so that scores compare): Ben Amor's mean, sd and histogram of the deviations.
  std::vector<double> abs_dist(points.size(), -1);
  const Partial total =
      sum_blocks(evaluate(probe, result.pose, settings.tolerance_end_mm, false, &abs_dist));
  result.inliers = total.inliers;
  result.inlier_fraction =
      points.empty() ? 0.0 : static_cast<double>(total.inliers) / points.size();
  result.weighted_fraction = result.inlier_fraction;
  result.weighted_mse_mm2 = 0;
  if (hw.score && total_weight > 0) {
    result.weighted_fraction = std::min(1.0, total.sum_w / total_weight);  // rounding
    result.weighted_mse_mm2 = total.sum_w > 0 ? total.sum_wd2 / total.sum_w : 0.0;
  }
  const int bins = std::max(settings.histogram_bins, 1);
  result.histogram.assign(static_cast<std::size_t>(bins), 0);
  if (total.inliers > 0) {
    const double count = static_cast<double>(total.inliers);
    result.mse_mm2 = total.sum_d2 / count;
    result.mean_mm = total.sum_abs / count;
    result.sd_mm = std::sqrt(std::max(0.0, result.mse_mm2 - result.mean_mm * result.mean_mm));
    if (!hw.score) result.weighted_mse_mm2 = result.mse_mm2;
    const double per_bin = bins / std::max(settings.histogram_max_mm, 1e-12);
    for (const double d : abs_dist) {
      if (d < 0) continue;  // rejected
      const auto bin = static_cast<std::size_t>(std::min(d * per_bin, bins - 1.0));
      ++result.histogram[bin];
    }
  }
  result.score = match_score(result);
  return result;
}

}  // namespace mpuface
