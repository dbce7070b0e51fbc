// Analytic implicits with a known exact distance, and helpers shared by the bake, sampler and
// arena tests.
#pragma once

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "bake/bake.hpp"

namespace mpuface::testing {

constexpr double kPi = 3.14159265358979323846;

// f = |x| - R (exact distance); `squared` gives f = (|x|^2 - R^2) / (2R), whose zero set is the
// same sphere but whose f / |grad f| is only first order. Not covered where x > uncovered_x.
struct Sphere : Implicit {
  explicit Sphere(double radius = 50) : r(radius) {}
  double r;
  bool squared = false;
  double uncovered_x = 1e30;
  ImplicitEval evaluate(const Eigen::Vector3d& x, bool hessian) const override {
    ImplicitEval e;
    const double n = x.norm();
    e.covered = x.x() <= uncovered_x;
    e.value = squared ? (n * n - r * r) / (2 * r) : n - r;
    e.gradient = squared ? Eigen::Vector3d(x / r) : Eigen::Vector3d(x / std::max(n, 1e-12));
    if (hessian) {
      e.hessian =
          squared ? Eigen::Matrix3d(Eigen::Matrix3d::Identity() / r)
                  : Eigen::Matrix3d(
                        (Eigen::Matrix3d::Identity() - e.gradient * e.gradient.transpose()) / n);
    }
    return e;
  }
};

struct Plane : Implicit {
  ImplicitEval evaluate(const Eigen::Vector3d& x, bool) const override {
    ImplicitEval e;
    e.covered = true;
    e.value = x.z();
    e.gradient = Eigen::Vector3d::UnitZ();
    return e;
  }
};

// Fibonacci points on the sphere, about one per square millimetre.
inline std::vector<Eigen::Vector3f> sphere_samples(double r, double max_z = 1e30) {
  const int n = static_cast<int>(4 * kPi * r * r);
  std::vector<Eigen::Vector3f> pts;
  for (int i = 0; i < n; ++i) {
    const double z = 1 - (2 * i + 1.0) / n, s = std::sqrt(1 - z * z), a = i * 2.399963229728653;
    if (r * z <= max_z) pts.emplace_back(r * s * std::cos(a), r * s * std::sin(a), r * z);
  }
  return pts;
}

inline Eigen::Vector3f random_dir(std::mt19937& rng) {
  std::normal_distribution<float> g;
  return Eigen::Vector3f(g(rng), g(rng), g(rng)).normalized();
}

inline const TemplateGrid& sphere_grid() {  // R = 50, h = 1, a validity radius that covers +-2.3 mm
  static const TemplateGrid grid = [] {
    BakeSettings s;
    s.validity_radius_mm = 6;
    return bake(Sphere{}, sphere_samples(50), s);
  }();
  return grid;
}

// Samples a and b at `count` random points within +-spread_mm of the R = 50 sphere (seeded):
// the same validity everywhere, and bit-identical value and gradient where valid. Returns how
// many were valid (gtest assertions report the first difference).
inline int compare_sphere_samples(const TemplateGrid& a, const TemplateGrid& b, unsigned seed,
                                  int count, float spread_mm) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> off(-spread_mm, spread_mm);
  int valid = 0;
  for (int i = 0; i < count; ++i) {
    const Eigen::Vector3f p = random_dir(rng) * (50 + off(rng));
    const TemplateSample sa = sample(a, p), sb = sample(b, p);
    EXPECT_EQ(sa.valid, sb.valid) << p.transpose();
    if (sa.valid != sb.valid) return valid;
    if (!sa.valid) continue;
    ++valid;
    EXPECT_EQ(sa.value, sb.value) << p.transpose();
    EXPECT_EQ(sa.gradient, sb.gradient) << p.transpose();
    if (sa.value != sb.value || sa.gradient != sb.gradient) return valid;
  }
  return valid;
}

// The code of grid sample (x, y, z); 1000 where its brick is empty or the voxel invalid.
inline int code_at(const TemplateGrid& g, int x, int y, int z) {
  constexpr int kL = MPU_BRICK_LOG2, kM = MPU_BRICK_DIM - 1, kD = MPU_BRICK_DIM;
  const int b = g.brick_index[(x >> kL) + g.bricks[0] * ((y >> kL) + g.bricks[1] * (z >> kL))];
  const int code =
      b < 0 ? 1000 : g.codes[b * MPU_BRICK_VOXELS + (x & kM) + kD * ((y & kM) + kD * (z & kM))];
  return code == MPU_CODE_INVALID ? 1000 : code;
}

}  // namespace mpuface::testing
