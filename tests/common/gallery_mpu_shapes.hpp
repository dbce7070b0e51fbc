// Analytic shapes for the MPU tests: samplers with exact normals (about one sample per
// spacing^2), true signed distances, Gaussian noise and blob-shaped holes; and helpers on an
// Implicit (Newton projection, level-set mean curvature, surface error).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <numbers>
#include <random>
#include <vector>

#include <Eigen/Core>

#include "mpu/implicit.hpp"

namespace mpuface::testing::shapes {

struct Samples {
  std::vector<Eigen::Vector3f> points, normals;
  std::size_t size() const { return points.size(); }
  void add(const Eigen::Vector3d& p, const Eigen::Vector3d& n) {
    points.push_back(p.cast<float>());
    normals.push_back(n.normalized().cast<float>());
  }
};

// Fibonacci lattice on the unit sphere.
inline Eigen::Vector3d fibonacci(std::size_t i, std::size_t n) {
  const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
  const double z = 1.0 - (2.0 * static_cast<double>(i) + 1.0) / static_cast<double>(n);
  const double rho = std::sqrt(std::max(0.0, 1.0 - z * z));
  const double phi = golden * static_cast<double>(i);
  return {rho * std::cos(phi), rho * std::sin(phi), z};
}

inline Samples sphere(double radius, double spacing) {
  const auto n =
      static_cast<std::size_t>(4 * std::numbers::pi * radius * radius / (spacing * spacing));
  Samples s;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d u = fibonacci(i, n);
    s.add(radius * u, u);
  }
  return s;
}
inline double sphere_distance(const Eigen::Vector3d& x, double radius) {
  return x.norm() - radius;
}

// Axis-aligned ellipsoid with semi-axes a, b, c (Fibonacci directions stretched; the density
// varies with the axes, about one sample per spacing^2 on average).
inline Samples ellipsoid(double a, double b, double c, double spacing) {
  const double p = 1.6075;  // Knud Thomsen's surface-area approximation
  const double area =
      4 * std::numbers::pi *
      std::pow((std::pow(a * b, p) + std::pow(a * c, p) + std::pow(b * c, p)) / 3, 1 / p);
  const auto n = static_cast<std::size_t>(area / (spacing * spacing));
  Samples s;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d u = fibonacci(i, n);
    const Eigen::Vector3d x(a * u.x(), b * u.y(), c * u.z());
    s.add(x, Eigen::Vector3d(x.x() / (a * a), x.y() / (b * b), x.z() / (c * c)));
  }
  return s;
}

// Torus about the z axis: tube radius r around a circle of radius big_r.
inline Samples torus(double big_r, double r, double spacing) {
  Samples s;
  const int rings = static_cast<int>(std::round(2 * std::numbers::pi * r / spacing));
  for (int i = 0; i < rings; ++i) {
    const double theta = 2 * std::numbers::pi * i / rings;
    const double rho = big_r + r * std::cos(theta);
    const int around = static_cast<int>(std::round(2 * std::numbers::pi * rho / spacing));
    for (int j = 0; j < around; ++j) {
      const double phi = 2 * std::numbers::pi * (j + 0.5 * (i % 2)) / around;
      const Eigen::Vector3d n(std::cos(theta) * std::cos(phi), std::cos(theta) * std::sin(phi),
                              std::sin(theta));
      s.add(Eigen::Vector3d(big_r * std::cos(phi), big_r * std::sin(phi), 0) + r * n, n);
    }
  }
  return s;
}
inline double torus_distance(const Eigen::Vector3d& x, double big_r, double r) {
  return std::hypot(std::hypot(x.x(), x.y()) - big_r, x.z()) - r;
}

// The square [-half, half]^2 of the plane z = 0, normals +z: an open surface.
inline Samples plane(double half, double spacing) {
  Samples s;
  const int n = static_cast<int>(std::round(2 * half / spacing));
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j)
      s.add(Eigen::Vector3d(-half + i * spacing, -half + j * spacing, 0), Eigen::Vector3d::UnitZ());
  return s;
}

// The faces of the cube [-half, half]^3, each sample with its face's normal (the edges and
// corners appear once per face).
inline Samples cube(double half, double spacing) {
  Samples s;
  const int n = static_cast<int>(std::round(half / spacing));
  for (int axis = 0; axis < 3; ++axis)
    for (int sign : {-1, 1})
      for (int i = -n; i <= n; ++i)
        for (int j = -n; j <= n; ++j) {
          Eigen::Vector3d p, normal = Eigen::Vector3d::Zero();
          p[axis] = sign * half, p[(axis + 1) % 3] = i * spacing, p[(axis + 2) % 3] = j * spacing;
          normal[axis] = sign;
          s.add(p, normal);
        }
  return s;
}
inline double cube_distance(const Eigen::Vector3d& x, double half) {
  const Eigen::Vector3d q = x.cwiseAbs() - Eigen::Vector3d::Constant(half);
  return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
}

// Isotropic Gaussian position noise (sigma per axis); normals stay exact.
inline void add_noise(Samples& s, double sigma, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<float> g(0.0f, static_cast<float>(sigma));
  for (auto& p : s.points) p += Eigen::Vector3f(g(rng), g(rng), g(rng));
}

// Removes about `fraction` of the samples in random blobs of radius `blob_mm`.
inline void remove_blobs(Samples& s, double fraction, double blob_mm, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<char> gone(s.size(), 0);
  std::size_t removed = 0;
  const auto target = static_cast<std::size_t>(fraction * static_cast<double>(s.size()));
  std::uniform_int_distribution<std::size_t> pick(0, s.size() - 1);
  while (removed < target) {
    const Eigen::Vector3f c = s.points[pick(rng)];
    for (std::size_t i = 0; i < s.size() && removed < target; ++i)
      if (!gone[i] && (s.points[i] - c).norm() < blob_mm) gone[i] = 1, ++removed;
  }
  Samples kept;
  for (std::size_t i = 0; i < s.size(); ++i)
    if (!gone[i]) kept.points.push_back(s.points[i]), kept.normals.push_back(s.normals[i]);
  s = std::move(kept);
}

using Distance = std::function<double(const Eigen::Vector3d&)>;

inline double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180 /
         std::numbers::pi;
}

// Newton steps x <- x - f grad f / |grad f|^2 onto f = 0 (spec 2).
inline Eigen::Vector3d project(const mpuface::Implicit& f, Eigen::Vector3d x, int steps = 5) {
  for (int k = 0; k < steps; ++k) {
    const mpuface::ImplicitEval e = f.evaluate(x);
    if (!e.covered || e.gradient.squaredNorm() == 0) break;
    x -= e.value * e.gradient / e.gradient.squaredNorm();
  }
  return x;
}

// Mean curvature of the level set (Goldman 2005, spec 3): H = (|g|^2 tr Hs - g^T Hs g)/(2|g|^3).
inline double mean_curvature(const mpuface::ImplicitEval& e) {
  const Eigen::Vector3d& g = e.gradient;
  const double g2 = g.squaredNorm();
  return (g2 * e.hessian.trace() - g.dot(e.hessian * g)) / (2 * g2 * std::sqrt(g2));
}

// Surface error of the zero set where data exist: samples Newton-projected onto f = 0.
inline double surface_rms(const mpuface::Implicit& f, const Samples& s, const Distance& truth) {
  double sum = 0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < s.size(); i += 3) {
    const Eigen::Vector3d x = project(f, s.points[i].cast<double>());
    sum += truth(x) * truth(x);
    ++n;
  }
  return std::sqrt(sum / static_cast<double>(n));
}

}  // namespace mpuface::testing::shapes
