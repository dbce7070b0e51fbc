// Synthetic surfaces shared by the geometry preprocessing tests.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>

#include <Eigen/Core>

#include "mpuface/scan.hpp"

namespace mpuface::testing {

constexpr float kPiF = 3.14159265358979f;

inline float degrees(const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0f, 1.0f)) * 180.0f / kPiF;
}

// Each point's index, in its colour: survives any filter that keeps colours aligned.
inline Rgb id_color(std::size_t i) {
  return {static_cast<std::uint8_t>(i), static_cast<std::uint8_t>(i >> 8),
          static_cast<std::uint8_t>(i >> 16)};
}
inline std::size_t color_id(const Rgb& c) {
  return c[0] | (c[1] << 8) | (c[2] << 16);
}

// An n x n grid at spacing h on z = 0 plus N(0, sigma) noise in z; triangulated, id colours.
inline Scan plane_grid(int n, float h, float sigma, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> noise(0.0f, sigma);
  Scan s;
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      s.points.emplace_back(i * h, j * h, sigma > 0 ? noise(rng) : 0.0f);
      s.colors.push_back(id_color(s.colors.size()));
    }
  }
  const auto id = [n](int i, int j) { return static_cast<std::uint32_t>(j * n + i); };
  for (int j = 0; j + 1 < n; ++j) {
    for (int i = 0; i + 1 < n; ++i) {
      s.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      s.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  }
  return s;
}

// A Fibonacci sphere of radius r at centre c, about `spacing` between neighbours.
inline Scan sphere(float r, float spacing, const Eigen::Vector3f& c = Eigen::Vector3f::Zero()) {
  const int n = static_cast<int>(4 * kPiF * r * r / (spacing * spacing));
  Scan s;
  for (int i = 0; i < n; ++i) {
    const float z = 1.0f - (2.0f * i + 1.0f) / static_cast<float>(n);
    const float rho = std::sqrt(1.0f - z * z), phi = static_cast<float>(i) * 2.39996323f;
    s.points.push_back(c + r * Eigen::Vector3f(rho * std::cos(phi), rho * std::sin(phi), z));
  }
  return s;
}
}  // namespace mpuface::testing
