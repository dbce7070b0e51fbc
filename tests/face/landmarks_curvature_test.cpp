// Curvature of implicit surfaces (host/face/curvature): Goldman's H and K on analytic
// implicits with known curvature, the sign convention of the spec (Sect. 3: f > 0 outside gives
// H = +1/r on a sphere), the HK classes, and sample_surface on analytic shapes and on MPU fits.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <limits>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "face/curvature.hpp"
#include "gallery_mpu_shapes.hpp"
#include "mpu/mpu_implicit.hpp"

namespace {

using mpuface::Curvature;
using mpuface::HkClass;
using mpuface::HkThresholds;
using mpuface::Implicit;
using mpuface::ImplicitEval;
using mpuface::MpuImplicit;
using mpuface::MpuLevel;
using mpuface::MpuSettings;
using mpuface::SurfaceSample;
namespace shapes = mpuface::testing::shapes;
using Eigen::Matrix3d;
using Eigen::Vector3d;
using Eigen::Vector3f;

// An analytic implicit from a function that fills value, gradient and Hessian; covered inside
// a ball of radius `support` about the origin.
class AnalyticImplicit : public Implicit {
 public:
  using Fn = std::function<void(const Vector3d&, ImplicitEval&)>;
  explicit AnalyticImplicit(Fn fn, double support = 1e9) : fn_(std::move(fn)), support_(support) {}
  ImplicitEval evaluate(const Vector3d& x, bool hessian = false) const override {
    ImplicitEval e;
    e.covered = x.norm() <= support_;
    if (!e.covered) return e;
    fn_(x, e);
    if (!hessian) e.hessian.setZero();
    return e;
  }

 private:
  Fn fn_;
  double support_;
};

// f = s (|x| - r): s = +1 outside positive, s = -1 inside-out.
AnalyticImplicit sphere(double r, double s = 1) {
  return AnalyticImplicit([r, s](const Vector3d& x, ImplicitEval& e) {
    const double d = x.norm();
    const Vector3d n = x / d;
    e.value = s * (d - r);
    e.gradient = s * n;
    e.hessian = s * (Matrix3d::Identity() - n * n.transpose()) / d;
  });
}

// f = s (sqrt(x^2 + y^2) - r), axis z.
AnalyticImplicit cylinder(double r, double s = 1) {
  return AnalyticImplicit([r, s](const Vector3d& x, ImplicitEval& e) {
    const double rho = std::hypot(x.x(), x.y());
    const Vector3d n(x.x() / rho, x.y() / rho, 0);
    e.value = s * (rho - r);
    e.gradient = s * n;
    Matrix3d h = Matrix3d::Zero();
    h.topLeftCorner<2, 2>() = Eigen::Matrix2d::Identity() - n.head<2>() * n.head<2>().transpose();
    e.hessian = s * h / rho;
  });
}

// f = x^2/a^2 + y^2/b^2 + z^2/c^2 - 1: not a distance, but its zero set is the ellipsoid.
AnalyticImplicit ellipsoid(double a, double b, double c) {
  const Vector3d w(1 / (a * a), 1 / (b * b), 1 / (c * c));
  return AnalyticImplicit([w](const Vector3d& x, ImplicitEval& e) {
    e.value = x.cwiseProduct(x).dot(w) - 1;
    e.gradient = 2 * x.cwiseProduct(w);
    e.hessian = (2 * w).asDiagonal();
  });
}

// f = z - (x^2 - y^2) / (2a): a saddle, k1,2 = +-1/a at the origin.
AnalyticImplicit saddle(double a) {
  return AnalyticImplicit([a](const Vector3d& x, ImplicitEval& e) {
    e.value = x.z() - (x.x() * x.x() - x.y() * x.y()) / (2 * a);
    e.gradient = Vector3d(-x.x() / a, x.y() / a, 1);
    e.hessian = Vector3d(-1 / a, 1 / a, 0).asDiagonal();
  });
}

// f = z.
AnalyticImplicit plane() {
  return AnalyticImplicit([](const Vector3d& x, ImplicitEval& e) {
    e.value = x.z();
    e.gradient = Vector3d::UnitZ();
    e.hessian.setZero();
  });
}

Curvature curvature_at(const Implicit& f, const Vector3d& x) {
  const ImplicitEval e = f.evaluate(x, true);
  return mpuface::implicit_curvature(e.gradient, e.hessian);
}

// |got - want| <= 2 % of |want|.
void expect_rel(double got, double want, const char* what, double rel = 0.02) {
  EXPECT_NEAR(got, want, rel * std::abs(want)) << what;
}

TEST(LandmarksCurvature, SphereIsOneOverR) {
  for (double r : {5.0, 10.0, 50.0}) {
    const AnalyticImplicit f = sphere(r);
    for (const Vector3d& dir :
         {Vector3d(0, 0, 1), Vector3d(1, -2, 0.5).normalized(), Vector3d(-1, 0, 0)}) {
      const Curvature c = curvature_at(f, r * dir);
      ASSERT_TRUE(c.valid) << r;
      expect_rel(c.mean, 1 / r, "H");
      expect_rel(c.gauss, 1 / (r * r), "K");
      expect_rel(c.k1, 1 / r, "k1");
      expect_rel(c.k2, 1 / r, "k2");
    }
  }
}

TEST(LandmarksCurvature, InsideOutSphereHasNegativeMean) {
  for (double r : {5.0, 10.0, 50.0}) {
    const Curvature c = curvature_at(sphere(r, -1), Vector3d(0, r, 0));
    ASSERT_TRUE(c.valid);
    expect_rel(c.mean, -1 / r, "H");
    expect_rel(c.gauss, 1 / (r * r), "K does not depend on the orientation");
    EXPECT_GE(c.k1, c.k2);
  }
}

TEST(LandmarksCurvature, CylinderIsHalfOverR) {
  for (double r : {5.0, 10.0, 50.0}) {
    const Vector3d x(r * std::cos(0.7), r * std::sin(0.7), 3.0);
    const Curvature c = curvature_at(cylinder(r), x);
    ASSERT_TRUE(c.valid);
    expect_rel(c.mean, 1 / (2 * r), "H");
    EXPECT_NEAR(c.gauss, 0, 1e-9) << "K";
    expect_rel(c.k1, 1 / r, "k1");
    EXPECT_NEAR(c.k2, 0, 1e-6) << "k2";
    const Curvature inv = curvature_at(cylinder(r, -1), x);
    expect_rel(inv.mean, -1 / (2 * r), "inverted H");
    EXPECT_NEAR(inv.gauss, 0, 1e-9) << "inverted K";
  }
}

TEST(LandmarksCurvature, EllipsoidAxisTips) {
  // At the tip (a, 0, 0) the principal curvatures are a/b^2 and a/c^2 (and cyclically).
  const double a = 40, b = 25, c = 15;
  const AnalyticImplicit f = ellipsoid(a, b, c);
  struct Tip {
    Vector3d x;
    double ka, kb;
  };
  const Tip tips[] = {{Vector3d(a, 0, 0), a / (b * b), a / (c * c)},
                      {Vector3d(0, -b, 0), b / (a * a), b / (c * c)},
                      {Vector3d(0, 0, c), c / (a * a), c / (b * b)}};
  for (const Tip& t : tips) {
    const Curvature k = curvature_at(f, t.x);
    ASSERT_TRUE(k.valid);
    expect_rel(k.mean, (t.ka + t.kb) / 2, "H");
    expect_rel(k.gauss, t.ka * t.kb, "K");
    expect_rel(k.k1, std::max(t.ka, t.kb), "k1");
    expect_rel(k.k2, std::min(t.ka, t.kb), "k2");
  }
}

TEST(LandmarksCurvature, SaddleIsHyperbolic) {
  for (double a : {5.0, 10.0, 20.0}) {
    const Curvature c = curvature_at(saddle(a), Vector3d::Zero());
    ASSERT_TRUE(c.valid);
    EXPECT_NEAR(c.mean, 0, 1e-12);
    expect_rel(c.gauss, -1 / (a * a), "K");
    expect_rel(c.k1, 1 / a, "k1");
    expect_rel(c.k2, -1 / a, "k2");
    EXPECT_LT(c.gauss, 0);
    EXPECT_EQ(mpuface::classify_hk(c), HkClass::kHyperbolic) << a;
  }
}

TEST(LandmarksCurvature, PlaneIsFlat) {
  const Curvature c = curvature_at(plane(), Vector3d(3, -4, 0));
  ASSERT_TRUE(c.valid);
  EXPECT_EQ(c.mean, 0);
  EXPECT_EQ(c.gauss, 0);
  EXPECT_EQ(mpuface::classify_hk(c), HkClass::kPlanar);
}

TEST(LandmarksCurvature, DefaultThresholdClasses) {
  const Vector3d on_sphere(0, 0, 10), on_cylinder(10, 0, 0);
  EXPECT_EQ(mpuface::classify_hk(curvature_at(sphere(10), on_sphere)), HkClass::kConvexElliptical);
  EXPECT_EQ(mpuface::classify_hk(curvature_at(sphere(10, -1), on_sphere)),
            HkClass::kConcaveElliptical);
  EXPECT_EQ(mpuface::classify_hk(curvature_at(cylinder(10), on_cylinder)),
            HkClass::kConvexCylindrical);
  EXPECT_EQ(mpuface::classify_hk(curvature_at(cylinder(10, -1), on_cylinder)),
            HkClass::kConcaveCylindrical);
  EXPECT_EQ(mpuface::classify_hk(curvature_at(plane(), Vector3d::Zero())), HkClass::kPlanar);
  // A large sphere (r = 500 mm: H = 2e-3, K = 4e-6) is below both default thresholds.
  EXPECT_EQ(mpuface::classify_hk(curvature_at(sphere(500), Vector3d(0, 0, 500))), HkClass::kPlanar);
  // Thresholds are inclusive on the flat side.
  Curvature c;
  c.mean = 5e-3, c.gauss = 1e-3, c.valid = true;
  EXPECT_EQ(mpuface::classify_hk(c), HkClass::kPlanar);
  c.gauss = -1e-3;
  EXPECT_EQ(mpuface::classify_hk(c), HkClass::kPlanar);
  HkThresholds loose;
  loose.eps_h_per_mm = 0.2, loose.eps_k_per_mm2 = 0.02;
  EXPECT_EQ(mpuface::classify_hk(curvature_at(sphere(10), on_sphere), loose), HkClass::kPlanar);
}

TEST(LandmarksCurvature, ClassNamesAndColoursAreDistinct) {
  std::vector<std::string> names;
  std::vector<std::array<std::uint8_t, 3>> colours;
  for (int i = 0; i < mpuface::kHkClassCount; ++i) {
    const auto c = static_cast<HkClass>(i);
    names.emplace_back(mpuface::hk_class_name(c));
    colours.push_back(mpuface::hk_class_colour(c));
  }
  EXPECT_EQ(names[static_cast<int>(HkClass::kConvexElliptical)], "convex_elliptical");
  EXPECT_EQ(names[static_cast<int>(HkClass::kConcaveElliptical)], "concave_elliptical");
  for (int i = 0; i < mpuface::kHkClassCount; ++i)
    for (int j = i + 1; j < mpuface::kHkClassCount; ++j) {
      EXPECT_NE(names[i], names[j]);
      EXPECT_NE(colours[i], colours[j]);
    }
}

TEST(LandmarksCurvature, ZeroGradientIsInvalid) {
  const Curvature c = mpuface::implicit_curvature(Vector3d::Zero(), Matrix3d::Identity());
  EXPECT_FALSE(c.valid);
  const Curvature nan = mpuface::implicit_curvature(
      Vector3d(std::numeric_limits<double>::quiet_NaN(), 0, 1), Matrix3d::Identity());
  EXPECT_FALSE(nan.valid);
  // f = |x|^2 - r^2 has a vanishing gradient at the centre.
  const AnalyticImplicit f([](const Vector3d& x, ImplicitEval& e) {
    e.value = x.squaredNorm() - 25;
    e.gradient = 2 * x;
    e.hessian = 2 * Matrix3d::Identity();
  });
  EXPECT_FALSE(curvature_at(f, Vector3d::Zero()).valid);
  EXPECT_TRUE(curvature_at(f, Vector3d(5, 0, 0)).valid);
  // sample_surface cannot move a point off the critical point: ok = false.
  const auto s = mpuface::sample_surface(f, {Vector3f::Zero()});
  ASSERT_EQ(s.size(), 1u);
  EXPECT_FALSE(s[0].ok);
}

// Points on the sphere of radius r, moved `offset` mm along the normal.
std::vector<Vector3f> offset_points(const shapes::Samples& s, float offset, std::size_t stride) {
  std::vector<Vector3f> out;
  for (std::size_t i = 0; i < s.size(); i += stride)
    out.push_back(s.points[i] + offset * s.normals[i]);
  return out;
}

TEST(LandmarksCurvature, SampleSurfaceProjectsAnalyticSphere) {
  const double r = 20;
  const shapes::Samples s = shapes::sphere(r, 2.0);
  for (float offset : {3.0f, -3.0f}) {
    const auto points = offset_points(s, offset, 1);
    const auto out = mpuface::sample_surface(sphere(r), points);
    ASSERT_EQ(out.size(), points.size());
    for (std::size_t i = 0; i < out.size(); ++i) {
      ASSERT_TRUE(out[i].ok) << i;
      EXPECT_EQ(out[i].source, i);
      EXPECT_NEAR(out[i].position.cast<double>().norm(), r, 1e-3) << i;
      EXPECT_NEAR(out[i].normal.dot(points[i].normalized()), 1.0f, 1e-5f) << i;
      EXPECT_NEAR(out[i].mean, 1 / r, 1e-4);
      EXPECT_NEAR(out[i].gauss, 1 / (r * r), 1e-5);
      EXPECT_EQ(out[i].hk, HkClass::kConvexElliptical);
    }
  }
}

TEST(LandmarksCurvature, SampleSurfaceEdgeCases) {
  const AnalyticImplicit f = AnalyticImplicit(
      [](const Vector3d& x, ImplicitEval& e) {
        const double d = x.norm();
        e.value = d - 20;
        e.gradient = x / d;
        e.hessian = (Matrix3d::Identity() - e.gradient * e.gradient.transpose()) / d;
      },
      60.0);
  EXPECT_TRUE(mpuface::sample_surface(f, {}).empty());
  const std::vector<Vector3f> points = {
      Vector3f(0, 0, 23),     // 3 mm off: projects
      Vector3f(0, 0, 30),     // 10 mm off: moves further than max_move_mm (8)
      Vector3f(0, 0, 500),    // outside the support: not covered
      Vector3f(1e30f, 0, 0),  // absurdly far: not covered, no crash
  };
  const auto out = mpuface::sample_surface(f, points);
  ASSERT_EQ(out.size(), points.size());
  EXPECT_TRUE(out[0].ok);
  EXPECT_NEAR(out[0].position.z(), 20.0f, 1e-3f);
  EXPECT_FALSE(out[1].ok);
  EXPECT_FALSE(out[2].ok);
  EXPECT_FALSE(out[3].ok);
  for (std::size_t i = 0; i < out.size(); ++i) EXPECT_EQ(out[i].source, i);
  mpuface::ProjectionSettings far;
  far.max_move_mm = 12;
  EXPECT_TRUE(mpuface::sample_surface(f, {points[1]}, {}, far)[0].ok);
}

double median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

MpuSettings exact_settings() {
  MpuSettings s;
  s.epsilon_mm = 0.01;  // exact samples
  return s;
}

// A cylinder about z of radius r from z = -half to half (open ends), exact normals.
shapes::Samples cylinder_samples(double r, double half, double spacing) {
  shapes::Samples s;
  const int around = static_cast<int>(std::round(2 * std::numbers::pi * r / spacing));
  const int rows = static_cast<int>(std::round(2 * half / spacing));
  for (int i = 0; i <= rows; ++i)
    for (int j = 0; j < around; ++j) {
      const double phi = 2 * std::numbers::pi * (j + 0.5 * (i % 2)) / around;
      const Vector3d n(std::cos(phi), std::sin(phi), 0);
      s.add(r * n + Vector3d(0, 0, -half + i * spacing), n);
    }
  return s;
}

struct Stats {
  std::size_t ok = 0, total = 0;
  double median_h = 0, median_k = 0, within5 = 0, worst_distance = 0;
};

// sample_surface on `f` from `points`: medians of H and K, the share of H within 5 % of
// true_h, and the largest distance of a projected point to the true surface.
Stats surface_stats(const Implicit& f, const std::vector<Vector3f>& points, double true_h,
                    const shapes::Distance& truth) {
  const auto out = mpuface::sample_surface(f, points);
  Stats st;
  st.total = out.size();
  std::vector<double> h, k;
  std::size_t within = 0;
  for (const SurfaceSample& s : out) {
    if (!s.ok) continue;
    ++st.ok;
    h.push_back(s.mean);
    k.push_back(s.gauss);
    within += std::abs(s.mean - true_h) <= 0.05 * std::abs(true_h);
    st.worst_distance = std::max(st.worst_distance, std::abs(truth(s.position.cast<double>())));
  }
  if (st.ok == 0) return st;
  st.median_h = median(h);
  st.median_k = median(k);
  st.within5 = static_cast<double>(within) / static_cast<double>(st.ok);
  return st;
}

TEST(LandmarksCurvature, MpuSphere) {
  const double r = 30;
  const shapes::Samples s = shapes::sphere(r, 1.0);
  const MpuImplicit mpu = MpuImplicit::fit(s.points, s.normals, exact_settings());
  const shapes::Distance truth = [r](const Vector3d& x) { return x.norm() - r; };
  for (float offset : {0.0f, 3.0f, -3.0f}) {
    const Stats st = surface_stats(mpu, offset_points(s, offset, 7), 1 / r, truth);
    std::printf(
        "[ sphere r=30, offset %+.0f ] %zu of %zu ok; median H*r %.4f, K*r^2 %.4f; "
        "%.1f %% within 5 %%; worst distance %.4f mm\n",
        offset, st.ok, st.total, st.median_h * r, st.median_k * r * r, 100 * st.within5,
        st.worst_distance);
    EXPECT_GE(st.ok, st.total * 99 / 100) << offset;
    EXPECT_NEAR(st.median_h * r, 1, 0.02) << offset;
    EXPECT_NEAR(st.median_k * r * r, 1, 0.02) << offset;
    EXPECT_GE(st.within5, 0.95) << offset;
    EXPECT_LT(st.worst_distance, 0.05) << offset;
  }
  // Samples far outside the octree's root are not covered, and do not crash.
  const auto far = mpuface::sample_surface(
      mpu, {Vector3f(500, 0, 0), Vector3f(0, -1e6f, 0), Vector3f(0, 0, 200)});
  for (const SurfaceSample& f : far) EXPECT_FALSE(f.ok);
  EXPECT_FALSE(mpu.evaluate(Vector3d(500, 0, 0)).covered);
}

TEST(LandmarksCurvature, MpuSphereCoarseLevels) {
  // The level caps of the landmark detector (L1 = 4, L2 = 5) still see a sphere of r = 30.
  const double r = 30;
  const shapes::Samples s = shapes::sphere(r, 1.0);
  const MpuImplicit mpu = MpuImplicit::fit(s.points, s.normals, exact_settings());
  const shapes::Distance truth = [r](const Vector3d& x) { return x.norm() - r; };
  for (int level : {3, 4, 5}) {
    const Stats st = surface_stats(MpuLevel(mpu, level), offset_points(s, 0, 7), 1 / r, truth);
    std::printf(
        "[ sphere r=30, level %d ] %zu of %zu ok; median H*r %.4f, K*r^2 %.4f; %.1f %% within "
        "5 %%; worst distance %.4f mm\n",
        level, st.ok, st.total, st.median_h * r, st.median_k * r * r, 100 * st.within5,
        st.worst_distance);
    EXPECT_GE(st.ok, st.total * 99 / 100) << level;
    EXPECT_NEAR(st.median_h * r, 1, 0.02) << level;
    EXPECT_NEAR(st.median_k * r * r, 1, 0.02) << level;
    EXPECT_LT(st.worst_distance, 0.05) << level;
  }
}

// The p-th quantile (0..1) of v.
double quantile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(p * static_cast<double>(v.size() - 1))];
}

TEST(LandmarksCurvature, MpuNoisySphereFaceSettings) {
  // Scanner-like noise (0.1 mm) and the face fit settings (epsilon 0.2 mm, depth 6, N_min 30).
  // Levels are depths of the octree, so their physical scale follows the root: with a face-sized
  // root (~230 mm: level 4 cells 14 mm, level 5 7 mm) the landmark levels measure the sphere;
  // with the sphere's own root (72 mm: level 5 cells 2.3 mm) level 5 follows the noise (printed
  // only: median K there is even negative).
  const double r = 30;
  shapes::Samples s = shapes::sphere(r, 1.0);
  shapes::add_noise(s, 0.1, 11);
  const std::vector<Vector3f> points = offset_points(s, 0, 7);
  const shapes::Distance truth = [r](const Vector3d& x) { return x.norm() - r; };
  MpuSettings settings;
  settings.epsilon_mm = 0.2;
  settings.max_level = 6;
  settings.n_min = 30;
  for (double root_scale : {3.84, 1.2}) {
    settings.root_scale = root_scale;
    const MpuImplicit mpu = MpuImplicit::fit(s.points, s.normals, settings);
    const bool face_sized = root_scale > 3;
    for (int level : {4, 5, 6}) {
      const auto out = mpuface::sample_surface(MpuLevel(mpu, level), points);
      std::vector<double> h, k;
      double worst = 0;
      for (const SurfaceSample& x : out) {
        if (!x.ok) continue;
        h.push_back(x.mean * r);
        k.push_back(x.gauss * r * r);
        worst = std::max(worst, std::abs(truth(x.position.cast<double>())));
      }
      ASSERT_GE(h.size(), out.size() * 99 / 100);
      std::printf(
          "[ noisy sphere r=30, root %.0f mm, level %d ] H*r p5 %.3f p50 %.3f p95 %.3f; "
          "K*r^2 p5 %.3f p50 %.3f p95 %.3f; worst distance %.3f mm\n",
          2 * mpu.root_half_edge(), level, quantile(h, 0.05), quantile(h, 0.5), quantile(h, 0.95),
          quantile(k, 0.05), quantile(k, 0.5), quantile(k, 0.95), worst);
      if (!face_sized || level > 5) continue;
      EXPECT_NEAR(quantile(h, 0.5), 1, 0.02) << level;
      EXPECT_NEAR(quantile(k, 0.5), 1, 0.03) << level;
      const double spread = level == 4 ? 0.08 : 0.2;  // of H at the 5th/95th percentiles
      EXPECT_GT(quantile(h, 0.05), 1 - spread) << level;
      EXPECT_LT(quantile(h, 0.95), 1 + spread) << level;
      EXPECT_LT(worst, 0.1) << level;
    }
  }
}

TEST(LandmarksCurvature, MpuCylinder) {
  const double r = 30, half = 60;
  const shapes::Samples s = cylinder_samples(r, half, 1.0);
  const MpuImplicit mpu = MpuImplicit::fit(s.points, s.normals, exact_settings());
  // Away from the open ends (|z| < half / 2).
  shapes::Samples middle;
  for (std::size_t i = 0; i < s.size(); ++i)
    if (std::abs(s.points[i].z()) < half / 2)
      middle.add(s.points[i].cast<double>(), s.normals[i].cast<double>());
  const shapes::Distance truth = [r](const Vector3d& x) { return std::hypot(x.x(), x.y()) - r; };
  for (float offset : {0.0f, 3.0f}) {
    const auto points = offset_points(middle, offset, 5);
    const Stats st = surface_stats(mpu, points, 1 / (2 * r), truth);
    std::printf(
        "[ cylinder r=30, offset %+.0f ] %zu of %zu ok; median H*2r %.4f, K*r^2 %.5f; "
        "%.1f %% within 5 %%; worst distance %.4f mm\n",
        offset, st.ok, st.total, st.median_h * 2 * r, st.median_k * r * r, 100 * st.within5,
        st.worst_distance);
    EXPECT_GE(st.ok, st.total * 99 / 100) << offset;
    EXPECT_NEAR(st.median_h * 2 * r, 1, 0.02) << offset;
    EXPECT_NEAR(st.median_k * r * r, 0, 0.02) << offset;  // |K| << 1/r^2
    EXPECT_GE(st.within5, 0.95) << offset;
    EXPECT_LT(st.worst_distance, 0.05) << offset;
    // Every sample is a ridge with the default thresholds (H = 0.0167, K ~ 0).
    std::size_t ridge = 0, ok = 0;
    for (const SurfaceSample& x : mpuface::sample_surface(mpu, points)) {
      ok += x.ok;
      ridge += x.ok && x.hk == HkClass::kConvexCylindrical;
    }
    EXPECT_GE(ridge, ok * 99 / 100) << offset;
  }
}

}  // namespace
