// MPU implicits (gallery/mpu): accuracy on analytic shapes, analytic derivatives, noise and
// holes, level caps, thread safety and input guards.
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <limits>

#include "gallery_mpu_shapes.hpp"
#include "mpu/mpu_implicit.hpp"
#include "test_util.hpp"

namespace {

using mpuface::ImplicitEval;
using mpuface::MpuImplicit;
using mpuface::MpuSettings;
namespace shapes = mpuface::testing::shapes;
using shapes::angle_deg;
using shapes::Distance;
using shapes::mean_curvature;
using shapes::surface_rms;

MpuSettings clean_settings() {
  MpuSettings s;
  s.epsilon_mm = 0.01;  // exact samples: far below the 0.02 mm asked of |f|
  return s;
}

// |f| at the samples, sign at +-2 mm along the true normal, gradient direction.
void check_clean_shape(const shapes::Samples& s, const char* name) {
  const MpuImplicit mpu = MpuImplicit::fit(s.points, s.normals, clean_settings());
  double max_f = 0, max_angle = 0;
  std::size_t wrong_sign = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const Eigen::Vector3d p = s.points[i].cast<double>(), n = s.normals[i].cast<double>();
    const ImplicitEval e = mpu.evaluate(p);
    ASSERT_TRUE(e.covered) << name << " sample " << i;
    max_f = std::max(max_f, std::abs(e.value));
    max_angle = std::max(max_angle, angle_deg(e.gradient, n));
    wrong_sign += !(mpu.evaluate(p + 2 * n).value > 0) + !(mpu.evaluate(p - 2 * n).value < 0);
  }
  const auto& st = mpu.stats();
  std::printf(
      "[ %s ] %zu points: %zu cells, depth %d, %.3f s; max |f| %.4f mm, max angle %.3f deg\n", name,
      s.size(), st.cells, st.depth, st.seconds, max_f, max_angle);
  EXPECT_LT(max_f, 0.02) << name;
  EXPECT_LT(max_angle, 2.0) << name;
  EXPECT_EQ(wrong_sign, 0u) << name;
}

TEST(GalleryMpu, SphereFitsSamples) {
  check_clean_shape(shapes::sphere(50, 1.0), "sphere");
}
TEST(GalleryMpu, EllipsoidFitsSamples) {
  check_clean_shape(shapes::ellipsoid(60, 45, 35, 1.0), "ellipsoid");
}
TEST(GalleryMpu, TorusFitsSamples) {
  check_clean_shape(shapes::torus(40, 15, 1.0), "torus");
}

// Distance of x to the nearest b-spline knot sphere (|x - c| = R/3 or R) of any cell.
double knot_margin(const MpuImplicit& mpu, const Eigen::Vector3d& x) {
  double m = std::numeric_limits<double>::infinity();
  for (const auto& c : mpu.cells()) {
    const double d = (x - c.center).norm();
    m = std::min({m, std::abs(d - c.radius), std::abs(d - c.radius / 3)});
  }
  return m;
}

// The analytic Hessian against central differences of the analytic gradient.
void check_hessian(const MpuImplicit& mpu, const shapes::Samples& s, const char* name) {
  constexpr double h = 1e-3;
  int checked = 0;
  double worst = 0;
  for (std::size_t i = 0; i < s.size() && checked < 150; i += 97) {
    const Eigen::Vector3d x = s.points[i].cast<double>() + 0.3 * s.normals[i].cast<double>();
    if (knot_margin(mpu, x) < 20 * h) continue;
    const ImplicitEval e = mpu.evaluate(x, true);
    Eigen::Matrix3d fd;
    for (int j = 0; j < 3; ++j) {
      const Eigen::Vector3d dx = h * Eigen::Vector3d::Unit(j);
      fd.col(j) = (mpu.evaluate(x + dx).gradient - mpu.evaluate(x - dx).gradient) / (2 * h);
    }
    const double rel = (e.hessian - fd).norm() / std::max(e.hessian.norm(), 1e-6);
    worst = std::max(worst, rel);
    EXPECT_LT(rel, 1e-4) << name << " at sample " << i;
    EXPECT_LT((e.hessian - e.hessian.transpose()).norm(), 1e-12 * e.hessian.norm());
    ++checked;
  }
  std::printf("[ %s ] Hessian vs finite differences at %d points: worst relative %.2e\n", name,
              checked, worst);
  EXPECT_GT(checked, 50) << name;
}

TEST(GalleryMpu, HessianMatchesFiniteDifferences) {
  const shapes::Samples torus = shapes::torus(40, 15, 1.0);
  check_hessian(MpuImplicit::fit(torus.points, torus.normals, clean_settings()), torus, "torus");
  shapes::Samples sphere = shapes::sphere(50, 1.0);
  shapes::add_noise(sphere, 0.1, 3);
  MpuSettings s;
  s.epsilon_mm = 0.1;
  s.max_level = 6;
  check_hessian(MpuImplicit::fit(sphere.points, sphere.normals, s), sphere, "noisy sphere");
}

TEST(GalleryMpu, SphereMeanCurvature) {
  const shapes::Samples s = shapes::sphere(50, 1.0);
  const MpuImplicit mpu = MpuImplicit::fit(s.points, s.normals, clean_settings());
  double worst = 0;
  for (std::size_t i = 0; i < s.size(); i += 13) {
    const ImplicitEval e = mpu.evaluate(s.points[i].cast<double>(), true);
    worst = std::max(worst, std::abs(mean_curvature(e) * 50 - 1));
  }
  std::printf("[ sphere ] mean curvature: worst relative error %.4f\n", worst);
  EXPECT_LT(worst, 0.03);
}

TEST(GalleryMpu, NoisyHoledSurfaceError) {
  struct Case {
    const char* name;
    shapes::Samples s;
    Distance truth;
  };
  Case cases[] = {
      {"sphere", shapes::sphere(50, 1.0), [](const Eigen::Vector3d& x) { return x.norm() - 50; }},
      {"torus", shapes::torus(40, 15, 1.0),
       [](const Eigen::Vector3d& x) { return shapes::torus_distance(x, 40, 15); }}};
  for (Case& c : cases) {
    shapes::add_noise(c.s, 0.3, 7);
    shapes::remove_blobs(c.s, 0.2, 6.0, 11);
    MpuSettings s;
    s.epsilon_mm = 0.3;
    s.max_level = 7;
    const MpuImplicit mpu = MpuImplicit::fit(c.s.points, c.s.normals, s);
    const double rms = surface_rms(mpu, c.s, c.truth);
    std::printf("[ noisy %s ] %zu points, %zu cells, depth %d: surface RMS %.3f mm\n", c.name,
                c.s.size(), mpu.stats().cells, mpu.stats().depth, rms);
    EXPECT_LT(rms, 0.3) << c.name;
  }
}

// Cells that contribute somewhere under a level cap (spec 2), by walking the tree.
std::size_t contributing(const MpuImplicit& mpu, int cap, int* deepest) {
  std::size_t n = 0;
  std::vector<std::int32_t> stack{0};
  while (!stack.empty()) {
    const auto& c = mpu.cells()[static_cast<std::size_t>(stack.back())];
    stack.pop_back();
    const bool fine = c.error <= mpu.settings().epsilon_mm || c.first_child < 0;
    if (!fine && c.level < cap) {
      for (int k = 0; k < 8; ++k) stack.push_back(c.first_child + k);
    } else {
      ++n;
      *deepest = std::max(*deepest, c.level);
    }
  }
  return n;
}

TEST(GalleryMpu, LevelCapsAreCoarserAndConst) {
  shapes::Samples s = shapes::sphere(50, 1.0);
  shapes::add_noise(s, 0.3, 5);
  MpuSettings settings;
  settings.epsilon_mm = 0.1;
  settings.max_level = 7;
  const MpuImplicit mpu = MpuImplicit::fit(s.points, s.normals, settings);
  const std::size_t cells = mpu.cells().size();
  const auto q_root = mpu.cells()[0].q;
  const auto truth = [](const Eigen::Vector3d& x) { return x.norm() - 50; };
  std::size_t previous = 0;
  for (int cap : {3, 4, 5, 7}) {
    int deepest = 0;
    const std::size_t n = contributing(mpu, cap, &deepest);
    EXPECT_LE(deepest, cap);
    EXPECT_GT(n, previous) << "cap " << cap << " is not finer than the one before";
    previous = n;
    const mpuface::MpuLevel level(mpu, cap);
    const double rms = surface_rms(level, s, truth);
    std::printf("[ level cap %d ] %zu contributing cells, surface RMS %.3f mm\n", cap, n, rms);
    EXPECT_LT(rms, 0.5) << "cap " << cap;
  }
  EXPECT_EQ(mpu.cells().size(), cells);  // nothing refitted or split by the evaluations
  EXPECT_EQ(mpu.cells()[0].q, q_root);
  const Eigen::Vector3d x(0, 0, 50.2);
  EXPECT_EQ(mpu.evaluate_level(x, 3).value, mpu.evaluate_level(x, 3).value);
  EXPECT_NE(mpu.evaluate_level(x, 3).value, mpu.evaluate(x).value);
}

TEST(GalleryMpu, ParallelEvaluationEqualsSerial) {
  shapes::Samples s = shapes::torus(40, 15, 1.0);
  shapes::add_noise(s, 0.2, 9);
  MpuSettings settings;
  settings.epsilon_mm = 0.1;
  const MpuImplicit mpu = MpuImplicit::fit(s.points, s.normals, settings);
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);  // the tree does not depend on the thread count
  const MpuImplicit serial_fit = MpuImplicit::fit(s.points, s.normals, settings);
  omp_set_num_threads(threads);
  ASSERT_EQ(serial_fit.cells().size(), mpu.cells().size());
  for (std::size_t i = 0; i < mpu.cells().size(); ++i)
    ASSERT_EQ(serial_fit.cells()[i].q, mpu.cells()[i].q) << "cell " << i;
  const auto n = static_cast<std::ptrdiff_t>(s.size());
  std::vector<ImplicitEval> serial(s.size()), parallel(s.size());
  auto at = [&](std::ptrdiff_t i) -> Eigen::Vector3d {
    return s.points[static_cast<std::size_t>(i)].cast<double>() + Eigen::Vector3d(0.3, -0.2, 0.1);
  };
  for (std::ptrdiff_t i = 0; i < n; ++i)
    serial[static_cast<std::size_t>(i)] = mpu.evaluate(at(i), true);
#pragma omp parallel for schedule(dynamic, 64)
  for (std::ptrdiff_t i = 0; i < n; ++i)
    parallel[static_cast<std::size_t>(i)] = mpu.evaluate(at(i), true);
  for (std::size_t i = 0; i < s.size(); ++i) {
    ASSERT_EQ(serial[i].value, parallel[i].value) << i;
    ASSERT_EQ(serial[i].gradient, parallel[i].gradient) << i;
    ASSERT_EQ(serial[i].hessian, parallel[i].hessian) << i;
    ASSERT_EQ(serial[i].covered, parallel[i].covered) << i;
  }
}

TEST(GalleryMpu, InputGuards) {
  using mpuface::ErrorKind;
  using mpuface::testing::expect_error;
  const shapes::Samples s = shapes::sphere(10, 1.0);
  const std::vector<Eigen::Vector3f> few(s.points.begin(), s.points.begin() + 50);
  const std::vector<Eigen::Vector3f> few_n(s.normals.begin(), s.normals.begin() + 50);
  expect_error([&] { MpuImplicit::fit(few, few_n); }, ErrorKind::kUsage, "too few points");
  expect_error([&] { MpuImplicit::fit(s.points, few_n); }, ErrorKind::kUsage, "normals for");
  auto bad = s.points;
  bad[17].y() = std::numeric_limits<float>::quiet_NaN();
  expect_error([&] { MpuImplicit::fit(bad, s.normals); }, ErrorKind::kUsage, "not finite");
  auto bad_n = s.normals;
  bad_n[3] = Eigen::Vector3f::Zero();
  expect_error([&] { MpuImplicit::fit(s.points, bad_n); }, ErrorKind::kUsage, "zero length");
  const std::vector<Eigen::Vector3f> same(200, Eigen::Vector3f(1, 2, 3));
  const std::vector<Eigen::Vector3f> up(200, Eigen::Vector3f::UnitZ());
  expect_error([&] { MpuImplicit::fit(same, up); }, ErrorKind::kUsage, "all points are equal");
  MpuSettings bad_settings;
  bad_settings.lambda = 0;
  expect_error([&] { MpuImplicit::fit(s.points, s.normals, bad_settings); }, ErrorKind::kUsage,
               "invalid settings");
}

TEST(GalleryMpu, OpenPlane) {
  const shapes::Samples s = shapes::plane(50, 1.0);
  const MpuImplicit mpu = MpuImplicit::fit(s.points, s.normals);
  for (std::size_t i = 0; i < s.size(); i += 37) {
    const Eigen::Vector3d p = s.points[i].cast<double>();
    const ImplicitEval e = mpu.evaluate(p, true);
    ASSERT_TRUE(e.covered);
    EXPECT_LT(std::abs(e.value), 1e-6);
    EXPECT_LT(angle_deg(e.gradient, Eigen::Vector3d::UnitZ()), 1e-3);
    EXPECT_GT(mpu.evaluate(p + Eigen::Vector3d(0, 0, 2)).value, 0);
    EXPECT_LT(mpu.evaluate(p - Eigen::Vector3d(0, 0, 2)).value, 0);
  }
  EXPECT_FALSE(mpu.evaluate(Eigen::Vector3d(0, 0, 1e4)).covered);  // outside every support
}

TEST(GalleryMpu, TinyInputTerminates) {
  shapes::Samples s = shapes::sphere(5, 2.0);  // 31 points, ball growth capped everywhere
  s.points.resize(8), s.normals.resize(8);
  MpuSettings settings;
  settings.min_points = 4;
  settings.max_growth_steps = 20;
  const MpuImplicit mpu = MpuImplicit::fit(s.points, s.normals, settings);
  EXPECT_GT(mpu.stats().fits[static_cast<int>(mpuface::FitKind::kPlane)], 0u);
  const ImplicitEval e = mpu.evaluate(s.points[0].cast<double>(), true);
  EXPECT_TRUE(e.covered);
  EXPECT_TRUE(std::isfinite(e.value) && e.gradient.allFinite() && e.hessian.allFinite());
}

TEST(GalleryMpu, SharpEdgesOfACube) {
  const shapes::Samples s = shapes::cube(20, 1.0);
  MpuSettings settings = clean_settings();
  settings.sharp = true;
  settings.max_level = 7;
  const MpuImplicit mpu = MpuImplicit::fit(s.points, s.normals, settings);
  EXPECT_GT(mpu.stats().fits[static_cast<int>(mpuface::FitKind::kEdge)], 0u);
  const auto box = [](const Eigen::Vector3d& x) { return shapes::cube_distance(x, 20); };
  std::size_t bad = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const Eigen::Vector3d p = s.points[i].cast<double>(), n = s.normals[i].cast<double>();
    bad += !(std::abs(mpu.evaluate(p).value) < 0.05);
    for (const Eigen::Vector3d& x : {Eigen::Vector3d(p + 2 * n), Eigen::Vector3d(p - 2 * n)})
      if (std::abs(box(x)) > 1) bad += !(mpu.evaluate(x).value * box(x) > 0);
  }
  EXPECT_LT(bad, s.size() / 50) << "of " << s.size();
}

}  // namespace
