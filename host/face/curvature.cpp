#include "face/curvature.hpp"

#include <algorithm>
#include <cmath>

namespace mpuface {

Curvature implicit_curvature(const Eigen::Vector3d& g, const Eigen::Matrix3d& h) {
  Curvature c;
  const double g2 = g.squaredNorm();
  if (!(g2 > 1e-24) || !std::isfinite(g2)) return c;
  const double gn = std::sqrt(g2);
  // adj(Hs), the transposed cofactor matrix (Hs is symmetric, so adj is too).
  Eigen::Matrix3d adj;
  adj(0, 0) = h(1, 1) * h(2, 2) - h(1, 2) * h(2, 1);
  adj(0, 1) = h(0, 2) * h(2, 1) - h(0, 1) * h(2, 2);
  adj(0, 2) = h(0, 1) * h(1, 2) - h(0, 2) * h(1, 1);
  adj(1, 0) = h(1, 2) * h(2, 0) - h(1, 0) * h(2, 2);
  adj(1, 1) = h(0, 0) * h(2, 2) - h(0, 2) * h(2, 0);
  adj(1, 2) = h(0, 2) * h(1, 0) - h(0, 0) * h(1, 2);
  adj(2, 0) = h(1, 0) * h(2, 1) - h(1, 1) * h(2, 0);
  adj(2, 1) = h(0, 1) * h(2, 0) - h(0, 0) * h(2, 1);
  adj(2, 2) = h(0, 0) * h(1, 1) - h(0, 1) * h(1, 0);
  // Goldman (2005): Gaussian and mean curvature of the level set through x.
  c.gauss = g.dot(adj * g) / (g2 * g2);
  c.mean = (g2 * h.trace() - g.dot(h * g)) / (2.0 * g2 * gn);
  const double root = std::sqrt(std::max(c.mean * c.mean - c.gauss, 0.0));
  c.k1 = c.mean + root;
  c.k2 = c.mean - root;
  c.valid = std::isfinite(c.gauss) && std::isfinite(c.mean);
  return c;
}

HkClass classify_hk(const Curvature& c, const HkThresholds& t) {
  // Besl-Jain's table uses H_BJ = -H (spec Sect. 3); here the tests are written on H directly.
  if (c.gauss < -t.eps_k_per_mm2) return HkClass::kHyperbolic;
  const bool elliptical = c.gauss > t.eps_k_per_mm2;
  if (c.mean > t.eps_h_per_mm) {
    return elliptical ? HkClass::kConvexElliptical : HkClass::kConvexCylindrical;
  }
  if (c.mean < -t.eps_h_per_mm) {
    return elliptical ? HkClass::kConcaveElliptical : HkClass::kConcaveCylindrical;
  }
  return HkClass::kPlanar;  // includes Besl-Jain's "impossible" K > 0, H ~ 0
}

const char* hk_class_name(HkClass c) {
  switch (c) {
    case HkClass::kHyperbolic:
      return "hyperbolic";
    case HkClass::kConvexCylindrical:
      return "convex_cylindrical";
    case HkClass::kConvexElliptical:
      return "convex_elliptical";
    case HkClass::kPlanar:
      return "planar";
    case HkClass::kConcaveCylindrical:
      return "concave_cylindrical";
    case HkClass::kConcaveElliptical:
      return "concave_elliptical";
  }
  return "unknown";
}

std::array<std::uint8_t, 3> hk_class_colour(HkClass c) {
  switch (c) {
    case HkClass::kHyperbolic:
      return {230, 200, 40};  // yellow
    case HkClass::kConvexCylindrical:
      return {240, 140, 60};  // orange
    case HkClass::kConvexElliptical:
      return {220, 40, 40};  // red: peaks (nose tip)
    case HkClass::kPlanar:
      return {200, 200, 200};  // grey
    case HkClass::kConcaveCylindrical:
      return {80, 170, 230};  // light blue
    case HkClass::kConcaveElliptical:
      return {40, 60, 200};  // dark blue: pits (eye corners)
  }
  return {0, 0, 0};
}

std::vector<SurfaceSample> sample_surface(const Implicit& f,
                                          const std::vector<Eigen::Vector3f>& points,
                                          const HkThresholds& thresholds,
                                          const ProjectionSettings& projection) {
  std::vector<SurfaceSample> out(points.size());
  const auto n = static_cast<std::ptrdiff_t>(points.size());
#pragma omp parallel for schedule(dynamic, 64)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    SurfaceSample& s = out[static_cast<std::size_t>(i)];
    s.source = static_cast<std::uint32_t>(i);
    const Eigen::Vector3d start = points[static_cast<std::size_t>(i)].cast<double>();
    Eigen::Vector3d x = start;
    bool settled = false;
    for (int it = 0; it < projection.max_iterations; ++it) {
      const ImplicitEval e = f.evaluate(x);
      const double g2 = e.gradient.squaredNorm();
      if (!e.covered || !(g2 > 1e-24)) break;
      const double step = e.value / std::sqrt(g2);
      x -= e.value * e.gradient / g2;
      if (std::abs(step) < projection.tolerance_mm) {
        settled = true;
        break;
      }
    }
    if (!settled || (x - start).norm() > projection.max_move_mm) continue;
    const ImplicitEval e = f.evaluate(x, true);
    if (!e.covered) continue;
    const Curvature c = implicit_curvature(e.gradient, e.hessian);
    if (!c.valid) continue;
    s.position = x.cast<float>();
    s.normal = e.gradient.normalized().cast<float>();
    s.mean = static_cast<float>(c.mean);
    s.gauss = static_cast<float>(c.gauss);
    s.hk = classify_hk(c, thresholds);
    s.ok = true;
  }
  return out;
}

}  // namespace mpuface
