// The deviation colormap of `mpuface match --out-aligned`: the aligned probe coloured
// by its signed distance to the template surface, the picture of Ben Amor et al.'s deviation
// statistics (ICPR 2006, Sect. 4) point by point. A diverging map over [-range, +range]:
// blue = the probe lies behind the template surface (f < 0), white ~ on it, red = in front
// (f > 0, the side the template's normals point to); grey = rejected (no valid voxel, or
// |f| beyond the final tolerance: the points the trimmed ICP ignored, Sect. 3).
#pragma once

#include <vector>

#include <Eigen/Geometry>

#include "bake/template.hpp"
#include "mpuface/scan.hpp"

namespace mpuface {

inline constexpr Rgb kRejectedColor{128, 128, 128};

// ColorBrewer RdBu (5 classes) interpolated linearly: -range -> dark blue, 0 -> near-white
// (247, 247, 247), +range -> dark red; clamped beyond +-range. A non-finite deviation or a
// range <= 0 gives kRejectedColor.
Rgb deviation_color(double signed_mm, double range_mm);

struct PointDeviation {
  float signed_mm = 0;  // f(pose * p) from the template grid (0 when rejected)
  bool inlier = false;  // valid voxel and |f| <= tolerance
};

// The signed deviation of every probe point after `pose`, read from the template's SDF: the same
// quantity and rejection as the adaptive ICP's final statistics (Hu & Liu 2013 eq. 6 uses f(p) as
// the distance along n), whichever matcher found the pose.
std::vector<PointDeviation> probe_deviations(const Scan& probe, const Eigen::Isometry3d& pose,
                                             const TemplateGrid& grid, double tolerance_mm);

// The probe moved by `pose` (points and normals; triangles kept) with one colour a point:
// deviation_color(d, tolerance_mm) for inliers, kRejectedColor for the rest.
Scan colour_by_deviation(const Scan& probe, const Eigen::Isometry3d& pose, const TemplateGrid& grid,
                         double tolerance_mm);

}  // namespace mpuface
