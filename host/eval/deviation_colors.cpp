#include "eval/deviation_colors.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "bake/bake.hpp"
#include "face/crop.hpp"

namespace mpuface {

namespace {

// ColorBrewer RdBu, 5 classes, from blue (t = -1) to red (t = +1), equally spaced.
constexpr std::array<Rgb, 5> kStops{{
    {5, 113, 176},    // -1: 0571b0
    {146, 197, 222},  // -0.5: 92c5de
    {247, 247, 247},  // 0: f7f7f7
    {244, 165, 130},  // +0.5: f4a582
    {202, 0, 32},     // +1: ca0020
}};

}  // namespace

Rgb deviation_color(double signed_mm, double range_mm) {
  if (!std::isfinite(signed_mm) || !(range_mm > 0) || !std::isfinite(range_mm)) {
    return kRejectedColor;
  }
  const double t = std::clamp(signed_mm / range_mm, -1.0, 1.0);               // [-1, 1]
  const double x = (t + 1.0) * 0.5 * static_cast<double>(kStops.size() - 1);  // [0, 4]
  const std::size_t i = std::min<std::size_t>(static_cast<std::size_t>(x), kStops.size() - 2);
  const double w = x - static_cast<double>(i);
  Rgb out{};
  for (std::size_t c = 0; c < 3; ++c) {
    const double v = (1.0 - w) * kStops[i][c] + w * kStops[i + 1][c];
    out[c] = static_cast<std::uint8_t>(std::lround(std::clamp(v, 0.0, 255.0)));
  }
  return out;
}

std::vector<PointDeviation> probe_deviations(const Scan& probe, const Eigen::Isometry3d& pose,
                                             const TemplateGrid& grid, double tolerance_mm) {
  std::vector<PointDeviation> out(probe.points.size());
  for (std::size_t i = 0; i < probe.points.size(); ++i) {
    const Eigen::Vector3f p = (pose * probe.points[i].cast<double>()).cast<float>();
    const TemplateSample s = sample(grid, p);
    if (!s.valid || !std::isfinite(s.value) || std::abs(s.value) > tolerance_mm) continue;
    out[i].signed_mm = s.value;
    out[i].inlier = true;
  }
  return out;
}

Scan colour_by_deviation(const Scan& probe, const Eigen::Isometry3d& pose, const TemplateGrid& grid,
                         double tolerance_mm) {
  Scan out = transform_scan(probe, pose);
  const std::vector<PointDeviation> d = probe_deviations(probe, pose, grid, tolerance_mm);
  out.colors.resize(out.points.size());
  for (std::size_t i = 0; i < d.size(); ++i) {
    out.colors[i] = d[i].inlier ? deviation_color(d[i].signed_mm, tolerance_mm) : kRejectedColor;
  }
  return out;
}

}  // namespace mpuface
