// Helpers shared by the matcher tests.
#pragma once

#include <numbers>

#include <Eigen/Geometry>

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

}  // namespace mpuface::testing
