// Helpers shared by the matcher tests.
#pragma once

#include <algorithm>
#include <numbers>
#include <random>

#include <Eigen/Geometry>

#include "mpuface/scan.hpp"

namespace mpuface::testing {

// A rigid offset of `degrees` about a fixed oblique axis and `mm` along a fixed direction: the
// known perturbation the matcher tests recover.
inline Eigen::Isometry3d rigid_offset(double degrees, double mm) {
  Eigen::Isometry3d m = Eigen::Isometry3d::Identity();
  m.linear() =
      Eigen::AngleAxisd(degrees * std::numbers::pi / 180, Eigen::Vector3d(1, 2, 3).normalized())
          .toRotationMatrix();
  m.translation() = mm * Eigen::Vector3d(1, -1, 2).normalized();
  return m;
}

// The registered gallery scan, every k-th point (~3,000), moved by `motion`, with Gaussian noise
// of `noise_mm` per coordinate (fixed seed); normals moved with it.
inline Scan probe_of(const Scan& gallery, const Eigen::Isometry3d& motion, float noise_mm = 0) {
  const std::size_t stride = std::max<std::size_t>(1, gallery.points.size() / 3000);
  const Eigen::Isometry3f m = motion.cast<float>();
  std::mt19937 rng(5);
  std::normal_distribution<float> noise(0.0f, 1.0f);
  Scan p;
  for (std::size_t i = stride / 2; i < gallery.points.size(); i += stride) {
    const Eigen::Vector3f e(noise(rng), noise(rng), noise(rng));
    p.points.push_back(m * (gallery.points[i] + noise_mm * e));
    p.normals.push_back(m.linear() * gallery.normals[i]);
  }
  return p;
}

}  // namespace mpuface::testing
