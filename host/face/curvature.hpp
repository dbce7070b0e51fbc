// Curvature of an implicit surface from its gradient and Hessian (Goldman 2005, "Curvature
// formulas for implicit curves and surfaces"), and the HK surface types of Besl & Jain that the
// paper (Hu & Liu, Sect. 2.2) uses to find the nose tip and the inner eye corners. Conventions
// (docs/design/mpu-implicits.md, Sect. 3): f > 0 outside, so H = +1/r on a sphere of
// radius r; a peak (nose tip) has H > 0 and K > 0, a pit (eye corner) H < 0 and K > 0.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "mpu/implicit.hpp"

namespace mpuface {

struct Curvature {
  double mean = 0;   // H, mm^-1 (+1/r on a sphere with f > 0 outside)
  double gauss = 0;  // K, mm^-2
  double k1 = 0;     // principal curvatures, k1 >= k2 (mm^-1)
  double k2 = 0;
  bool valid = false;  // false where the gradient vanishes
};

// Goldman (2005): K = g^T adj(Hs) g / |g|^4, H = (|g|^2 tr Hs - g^T Hs g) / (2 |g|^3),
// k1,2 = H +- sqrt(max(H^2 - K, 0)).
Curvature implicit_curvature(const Eigen::Vector3d& gradient, const Eigen::Matrix3d& hessian);

// The paper's six HK types (Besl-Jain's eight, with the three K < 0 types merged into
// hyperbolic and the impossible K > 0, H ~ 0 case counted as planar).
enum class HkClass : std::uint8_t {
  kHyperbolic,          // K < -eps_K (saddles)
  kConvexCylindrical,   // |K| <= eps_K, H > eps_H (ridge)
  kConvexElliptical,    // K > eps_K, H > eps_H (peak: nose tip)
  kPlanar,              // |K| <= eps_K, |H| <= eps_H
  kConcaveCylindrical,  // |K| <= eps_K, H < -eps_H (valley)
  kConcaveElliptical,   // K > eps_K, H < -eps_H (pit: inner eye corners)
};
inline constexpr int kHkClassCount = 6;

struct HkThresholds {
  double eps_h_per_mm = 5e-3;   // |H| at or below this is flat (mm^-1)
  double eps_k_per_mm2 = 1e-3;  // |K| at or below this is flat (mm^-2)
};

HkClass classify_hk(const Curvature& c, const HkThresholds& t = {});
const char* hk_class_name(HkClass c);                    // "hyperbolic", "convex_elliptical", ...
std::array<std::uint8_t, 3> hk_class_colour(HkClass c);  // the legend of `render --curvature`

// A sample projected onto the zero set of an implicit, with its curvature and HK type.
struct SurfaceSample {
  Eigen::Vector3f position = Eigen::Vector3f::Zero();  // on f = 0 (mm)
  Eigen::Vector3f normal = Eigen::Vector3f::Zero();    // grad f / |grad f|
  float mean = 0, gauss = 0;                           // H (mm^-1), K (mm^-2)
  HkClass hk = HkClass::kPlanar;
  bool ok = false;  // false: not covered, gradient vanished, or the projection did not settle
  std::uint32_t source = 0;  // index of the input point it was projected from
};

struct ProjectionSettings {
  int max_iterations = 10;     // Newton steps x <- x - f grad f / |grad f|^2
  double tolerance_mm = 1e-3;  // stop once |f| / |grad f| is below this
  double max_move_mm = 8.0;    // a sample that moves further is dropped (ok = false)
};

// Projects every point onto f = 0 and evaluates H, K and the HK type there (OpenMP).
std::vector<SurfaceSample> sample_surface(const Implicit& f,
                                          const std::vector<Eigen::Vector3f>& points,
                                          const HkThresholds& thresholds = {},
                                          const ProjectionSettings& projection = {});

}  // namespace mpuface
