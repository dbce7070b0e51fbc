// The shared ICP loop (icp.cpp) on analytic correspondences with exact closest points: known
// rigid offsets are recovered, the result does not depend on the thread count, and degenerate
// inputs (no points, all rejected, one point, a plane) give finite results.
#include <cmath>
#include <random>

#include <gtest/gtest.h>
#include <omp.h>

#include "match/matchers.hpp"
#include "match_test_util.hpp"
#include "registration/icp.hpp"

namespace mpuface {
namespace {

Eigen::Isometry3d offset(double degrees, double mm) {
  return testing::rigid_offset(degrees, mm);
}

double rotation_angle(const Eigen::Matrix3d& r) {
  return Eigen::AngleAxisd(r).angle();
}

// Sphere of radius 50 mm about c: the exact closest point.
Correspondence sphere_closest(const Eigen::Vector3d& p, const Eigen::Vector3d& c) {
  Correspondence out;
  const Eigen::Vector3d d = p - c;
  out.normal = d.normalized();
  out.target = c + 50.0 * out.normal;
  out.distance = d.norm() - 50.0;
  out.valid = true;
  return out;
}

// Plane z = 0 with three Gaussian bumps: z = h(x, y).
double bump_h(double x, double y, Eigen::Vector3d* grad, Eigen::Matrix2d* hess) {
  const double bumps[3][4] = {{-15, 10, 12, 14}, {20, 5, -8, 10}, {0, -25, 6, 16}};  // cx cy a s
  double h = 0;
  if (grad) grad->setZero();
  if (hess) hess->setZero();
  for (const auto& b : bumps) {
    const double dx = x - b[0], dy = y - b[1], s2 = b[3] * b[3];
    const double e = b[2] * std::exp(-(dx * dx + dy * dy) / (2 * s2));
    h += e;
    if (grad) *grad += Eigen::Vector3d(-dx / s2 * e, -dy / s2 * e, 0);
    if (hess) {
      *hess += e * Eigen::Matrix2d{{dx * dx / (s2 * s2) - 1 / s2, dx * dy / (s2 * s2)},
                                   {dx * dy / (s2 * s2), dy * dy / (s2 * s2) - 1 / s2}};
    }
  }
  return h;
}

// Exact closest point on the bump surface: Newton on |S(u, v) - p|^2 from (u, v) = (px, py).
Correspondence bumps_closest(const Eigen::Vector3d& p) {
  Eigen::Vector2d uv(p.x(), p.y());
  Eigen::Vector3d g;
  Eigen::Matrix2d hh;
  for (int it = 0; it < 30; ++it) {
    const double h = bump_h(uv.x(), uv.y(), &g, &hh);
    const Eigen::Vector3d s(uv.x(), uv.y(), h), su(1, 0, g.x()), sv(0, 1, g.y());
    const Eigen::Vector3d e = s - p;
    const Eigen::Vector2d grad(e.dot(su), e.dot(sv));
    Eigen::Matrix2d hess{{su.dot(su) + e.z() * hh(0, 0), su.dot(sv) + e.z() * hh(0, 1)},
                         {su.dot(sv) + e.z() * hh(1, 0), sv.dot(sv) + e.z() * hh(1, 1)}};
    const Eigen::Vector2d step = hess.ldlt().solve(-grad);
    uv += step;
    if (step.norm() < 1e-14) break;
  }
  const double h = bump_h(uv.x(), uv.y(), &g, nullptr);
  Correspondence out;
  out.target = Eigen::Vector3d(uv.x(), uv.y(), h);
  out.normal = Eigen::Vector3d(-g.x(), -g.y(), 1).normalized();
  out.distance = (p - out.target).dot(out.normal);
  out.valid = true;
  return out;
}

const CorrespondenceFn kBumps = [](const Eigen::Vector3d& p, const Eigen::Vector3d&) {
  return bumps_closest(p);
};

// A 40 x 40 grid on the bump surface over [-40, 40]^2, then moved by `m`.
std::vector<Eigen::Vector3f> bump_probe(const Eigen::Isometry3d& m) {
  std::vector<Eigen::Vector3f> pts;
  for (int i = 0; i < 40; ++i) {
    for (int j = 0; j < 40; ++j) {
      const double x = -40 + 80.0 * i / 39, y = -40 + 80.0 * j / 39;
      pts.push_back((m * Eigen::Vector3d(x, y, bump_h(x, y, nullptr, nullptr))).cast<float>());
    }
  }
  return pts;
}

IcpSettings tight() {
  IcpSettings s;
  s.max_iterations = 60;
  s.tolerance_start_mm = 20;
  s.min_translation_mm = 1e-8;
  s.min_rotation_rad = 1e-10;
  return s;
}

TEST(MatchIcp, RecoversOffsetOnBumps) {
  for (const double mag : {2.0, 5.0}) {
    const Eigen::Isometry3d m = offset(mag, mag);
    const std::vector<Eigen::Vector3f> probe = bump_probe(m);
    const MatchResult r = run_icp(probe, {}, kBumps, Eigen::Isometry3d::Identity(), tight());
    // The pose maps the probe back: pose = m^-1, up to the float rounding of the probe points.
    const Eigen::Isometry3d err = r.pose * m;
    EXPECT_TRUE(r.converged) << mag;
    EXPECT_LT(err.translation().norm(), 1e-4) << mag;
    EXPECT_LT(rotation_angle(err.linear()), 1e-6) << mag;
    EXPECT_EQ(r.inliers, probe.size());
    EXPECT_LT(r.mse_mm2, 1e-9);
    EXPECT_NEAR(r.score, 1.0, 1e-9);
  }
}

// A sphere turns freely about its centre: only where the centre goes is observable.
TEST(MatchIcp, RecoversSphereCentre) {
  const Eigen::Vector3d c(3, -2, 10);
  const CorrespondenceFn sphere = [&](const Eigen::Vector3d& p, const Eigen::Vector3d&) {
    return sphere_closest(p, c);
  };
  std::mt19937 rng(7);
  std::normal_distribution<double> g;
  std::vector<Eigen::Vector3f> probe;
  const Eigen::Isometry3d m = offset(5, 5);
  for (int i = 0; i < 2000; ++i) {
    Eigen::Vector3d d(g(rng), g(rng), std::abs(g(rng)));  // a cap: the half facing +z
    probe.push_back((m * (c + 50.0 * d.normalized())).cast<float>());
  }
  const MatchResult r = run_icp(probe, {}, sphere, Eigen::Isometry3d::Identity(), tight());
  EXPECT_TRUE(r.converged);
  EXPECT_LT((r.pose * (m * c) - c).norm(), 1e-4);
  EXPECT_TRUE(r.pose.linear().isUnitary(1e-12));
  EXPECT_EQ(r.inliers, probe.size());
  EXPECT_LT(r.mse_mm2, 1e-9);
}

TEST(MatchIcp, SameResultOnOneAndTwoThreads) {
  const std::vector<Eigen::Vector3f> probe = bump_probe(offset(5, 5));
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  const MatchResult one = run_icp(probe, {}, kBumps, Eigen::Isometry3d::Identity(), tight());
  omp_set_num_threads(2);
  const MatchResult two = run_icp(probe, {}, kBumps, Eigen::Isometry3d::Identity(), tight());
  omp_set_num_threads(threads);
  EXPECT_EQ(one.iterations, two.iterations);
  EXPECT_TRUE(one.pose.matrix() == two.pose.matrix());  // bitwise
  EXPECT_EQ(one.mse_mm2, two.mse_mm2);
  EXPECT_EQ(one.histogram, two.histogram);
}

// Statistics at the initial pose (no iterations): Ben Amor's mean, sd and histogram.
TEST(MatchIcp, DeviationStatistics) {
  const CorrespondenceFn plane = [](const Eigen::Vector3d& p, const Eigen::Vector3d&) {
    return Correspondence{{p.x(), p.y(), 0}, {0, 0, 1}, p.z(), true};
  };
  const std::vector<Eigen::Vector3f> probe = {
      {0, 0, 0.05f}, {1, 0, -0.15f}, {2, 0, 0.25f}, {3, 0, 1.5f}, {4, 0, 3.0f}};
  IcpSettings s;
  s.max_iterations = 0;
  s.histogram_bins = 10;
  s.histogram_max_mm = 1.0;
  const MatchResult r = run_icp(probe, {}, plane, Eigen::Isometry3d::Identity(), s);
  const double d[4] = {0.05, 0.15, 0.25, 1.5};  // 3.0 lies beyond tolerance_end (2 mm)
  const double mean = (d[0] + d[1] + d[2] + d[3]) / 4;
  const double mse = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2] + d[3] * d[3]) / 4;
  EXPECT_EQ(r.inliers, 4u);
  EXPECT_DOUBLE_EQ(r.inlier_fraction, 0.8);
  EXPECT_NEAR(r.mean_mm, mean, 1e-6);
  EXPECT_NEAR(r.mse_mm2, mse, 1e-6);
  EXPECT_NEAR(r.sd_mm, std::sqrt(mse - mean * mean), 1e-6);
  EXPECT_EQ(r.histogram, (std::vector<std::uint32_t>{1, 1, 1, 0, 0, 0, 0, 0, 0, 1}));
  EXPECT_NEAR(r.score, 0.8 * std::exp(-mse), 1e-6);
  EXPECT_EQ(r.iterations, 0);
}

TEST(MatchIcp, EmptyProbe) {
  const MatchResult r = run_icp({}, {}, kBumps, offset(1, 1));
  EXPECT_EQ(r.inliers, 0u);
  EXPECT_EQ(r.iterations, 0);
  EXPECT_FALSE(r.converged);
  EXPECT_EQ(r.score, 0.0);
  EXPECT_EQ(r.inlier_fraction, 0.0);
  EXPECT_TRUE(r.pose.isApprox(offset(1, 1)));
  EXPECT_EQ(r.histogram.size(), 20u);
}

TEST(MatchIcp, AllRejected) {
  IcpSettings s;
  s.tolerance_start_mm = s.tolerance_end_mm = 1e-9;
  const MatchResult r =
      run_icp(bump_probe(offset(5, 5)), {}, kBumps, Eigen::Isometry3d::Identity(), s);
  EXPECT_EQ(r.inliers, 0u);
  EXPECT_FALSE(r.converged);
  EXPECT_EQ(r.iterations, 0);
  EXPECT_TRUE(r.pose.matrix().allFinite());
  EXPECT_EQ(r.mse_mm2, 0.0);
  EXPECT_EQ(r.score, 0.0);
}

TEST(MatchIcp, SinglePoint) {
  const std::vector<Eigen::Vector3f> one = {{10, 5, 3}};
  const MatchResult skipped = run_icp(one, {}, kBumps, Eigen::Isometry3d::Identity());
  EXPECT_EQ(skipped.iterations, 0);  // fewer than min_inliers (6)
  IcpSettings s;
  s.min_inliers = 1;
  const MatchResult r = run_icp(one, {}, kBumps, Eigen::Isometry3d::Identity(), s);
  EXPECT_TRUE(r.pose.matrix().allFinite());
  EXPECT_TRUE(r.pose.linear().isUnitary(1e-12));
  EXPECT_EQ(r.inliers, 1u);
  EXPECT_LT(r.mse_mm2, 1e-6);  // the point ends on the surface
}

// A plane leaves rotation about its normal and sliding in it unobservable (J^T J has rank 3).
TEST(MatchIcp, DegeneratePlaneStaysFinite) {
  const CorrespondenceFn plane = [](const Eigen::Vector3d& p, const Eigen::Vector3d&) {
    return Correspondence{{p.x(), p.y(), 0}, {0, 0, 1}, p.z(), true};
  };
  std::vector<Eigen::Vector3f> probe;
  const Eigen::Isometry3d m = offset(3, 4);
  for (int i = 0; i < 30; ++i) {
    for (int j = 0; j < 30; ++j)
      probe.push_back((m * Eigen::Vector3d(i - 15, j - 15, 0)).cast<float>());
  }
  const MatchResult r = run_icp(probe, {}, plane, Eigen::Isometry3d::Identity(), tight());
  EXPECT_TRUE(r.pose.matrix().allFinite());
  EXPECT_TRUE(r.converged);
  EXPECT_LT(r.pose.translation().norm(), 10.0);  // the free motions do not run away
  for (const Eigen::Vector3f& p : probe) ASSERT_NEAR((r.pose * p.cast<double>()).z(), 0, 1e-5);
}

}  // namespace
}  // namespace mpuface

namespace mpuface {
namespace {

const CorrespondenceFn kPlaneZ0 = [](const Eigen::Vector3d& p, const Eigen::Vector3d&) {
  return Correspondence{{p.x(), p.y(), 0}, {0, 0, 1}, p.z(), true};
};

TEST(MatchIcpWeighting, WeightFollowsTheCanonicalHeight) {
  HeightWeighting w;  // low -25, high 45, min 0.15
  EXPECT_DOUBLE_EQ(w.at(-60), 0.15);
  EXPECT_DOUBLE_EQ(w.at(-25), 0.15);
  EXPECT_DOUBLE_EQ(w.at(10), 0.5);
  EXPECT_DOUBLE_EQ(w.at(45), 1.0);
  EXPECT_DOUBLE_EQ(w.at(80), 1.0);
  w.score = w.alignment = false;
  EXPECT_DOUBLE_EQ(w.at(-60), 1.0);
  HeightWeighting step{true, false, 10, 10, 0.2};  // an empty ramp is a step at high_mm
  EXPECT_DOUBLE_EQ(step.at(9), 0.2);
  EXPECT_DOUBLE_EQ(step.at(10), 1.0);
}

// Two points high on the face, two low (one beyond the tolerance): the weighted fraction and
// MSE by hand, and the plain ones beside them.
TEST(MatchIcpWeighting, ScoreWeightsInliersAndDeviationsByHeight) {
  const std::vector<Eigen::Vector3f> probe = {
      {0, 50, 0.1f}, {1, 50, 0.2f}, {0, -30, 1.5f}, {1, -30, 3.0f}};
  IcpSettings s;
  s.max_iterations = 0;
  const MatchResult r = run_icp(probe, {}, kPlaneZ0, Eigen::Isometry3d::Identity(), s);
  const double wl = 0.15, all = 2 + 2 * wl, inl = 2 + wl;
  EXPECT_EQ(r.inliers, 3u);
  EXPECT_DOUBLE_EQ(r.inlier_fraction, 0.75);
  EXPECT_NEAR(r.weighted_fraction, inl / all, 1e-12);
  const double wmse = (0.01 + 0.04 + wl * 2.25) / inl;
  EXPECT_NEAR(r.weighted_mse_mm2, wmse, 1e-6);
  EXPECT_NEAR(r.mse_mm2, (0.01 + 0.04 + 2.25) / 3, 1e-6);
  EXPECT_NEAR(r.score, inl / all * std::exp(-wmse), 1e-6);

  s.weighting.score = false;
  const MatchResult plain = run_icp(probe, {}, kPlaneZ0, Eigen::Isometry3d::Identity(), s);
  EXPECT_DOUBLE_EQ(plain.weighted_fraction, plain.inlier_fraction);
  EXPECT_DOUBLE_EQ(plain.weighted_mse_mm2, plain.mse_mm2);
  EXPECT_NEAR(plain.score, 0.75 * std::exp(-plain.mse_mm2), 1e-12);
  EXPECT_GT(r.score, plain.score);  // the deviating point is low on the face
}

// The lower half of a flat probe is lifted 1 mm (an expression): the weighted alignment keeps
// the upper half closer to the template than the plain one, which tilts to share the error.
TEST(MatchIcpWeighting, WeightedAlignmentFollowsTheUpperFace) {
  std::vector<Eigen::Vector3f> probe;
  for (int i = -20; i <= 20; ++i) {
    for (int j = -20; j <= 30; ++j) {
      const float y = 2.0f * j;
      probe.push_back({2.0f * i, y, y < -10 ? 1.0f : 0.0f});
    }
  }
  const auto upper_rms = [&](const MatchResult& r) {
    double sum = 0;
    int n = 0;
    for (const Eigen::Vector3f& p : probe) {
      if (p.y() < 30) continue;
      const double z = (r.pose * p.cast<double>()).z();
      sum += z * z;
      ++n;
    }
    return std::sqrt(sum / n);
  };
  IcpSettings s = tight();
  s.tolerance_end_mm = 2.0;
  s.weighting.alignment = false;
  const MatchResult plain = run_icp(probe, {}, kPlaneZ0, Eigen::Isometry3d::Identity(), s);
  s.weighting.alignment = true;
  const MatchResult weighted = run_icp(probe, {}, kPlaneZ0, Eigen::Isometry3d::Identity(), s);
  EXPECT_LT(upper_rms(weighted), 0.6 * upper_rms(plain))
      << upper_rms(weighted) << " vs " << upper_rms(plain);
  EXPECT_EQ(weighted.inliers, probe.size());
}

}  // namespace
}  // namespace mpuface
