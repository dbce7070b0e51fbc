// range_image_to_scan: the valid pixels of a range image as points, triangulated over the grid.
#include <cmath>
#include <cstdint>
#include <vector>

#include <Eigen/Geometry>

#include "mpuface/error.hpp"
#include "synth/scanner.hpp"

namespace mpuface::synth {

Scan range_image_to_points(const RangeImage& image) {
  Scan scan;
  for (std::size_t i = 0; i < image.valid.size(); ++i) {
    if (image.valid[i]) scan.points.push_back(image.point(static_cast<int>(i)));
  }
  return scan;
}

Scan range_image_to_scan(const RangeImage& image, float max_edge_mm) {
  std::vector<std::int32_t> pixel_to_point;
  return range_image_to_scan(image, max_edge_mm, pixel_to_point);
}

Scan range_image_to_scan(const RangeImage& image, float max_edge_mm,
                         std::vector<std::int32_t>& pixel_to_point) {
  const std::size_t n = static_cast<std::size_t>(image.width) * image.height;
  if (image.valid.size() != n || image.depth.size() != n || image.origin.size() != n ||
      image.direction.size() != n || image.normal.size() != n) {
    throw Error(ErrorKind::kInternal, "range_image_to_scan: range image arrays disagree in size");
  }
  Scan scan;
  pixel_to_point.assign(n, -1);
  for (std::size_t i = 0; i < n; ++i) {
    if (!image.valid[i]) continue;
    pixel_to_point[i] = static_cast<std::int32_t>(scan.points.size());
    scan.points.push_back(image.point(static_cast<int>(i)));
  }
  const float max_edge2 = max_edge_mm * max_edge_mm;
  const auto short_edge = [&](std::int32_t a, std::int32_t b) {
    return (scan.points[a] - scan.points[b]).squaredNorm() <= max_edge2;
  };
  const auto add = [&](std::int32_t a, std::int32_t b, std::int32_t c) {
    if (short_edge(a, b) && short_edge(b, c) && short_edge(c, a)) {
      scan.triangles.push_back({static_cast<std::uint32_t>(a), static_cast<std::uint32_t>(b),
                                static_cast<std::uint32_t>(c)});
    }
  };
  // Row 0 is at the top (+y), column 0 at the left (-x), so (top-left, bottom-left,
  // bottom-right) is counter-clockwise seen from the camera.
  for (int r = 0; r + 1 < image.height; ++r) {
    for (int c = 0; c + 1 < image.width; ++c) {
      const std::size_t i = static_cast<std::size_t>(r) * image.width + c;
      const std::int32_t tl = pixel_to_point[i], tr = pixel_to_point[i + 1];
      const std::int32_t bl = pixel_to_point[i + image.width];
      const std::int32_t br = pixel_to_point[i + image.width + 1];
      const int count = (tl >= 0) + (tr >= 0) + (bl >= 0) + (br >= 0);
      if (count == 4) {
        // Split along the shorter diagonal.
        if ((scan.points[tl] - scan.points[br]).squaredNorm() <=
            (scan.points[tr] - scan.points[bl]).squaredNorm()) {
          add(tl, bl, br);
          add(tl, br, tr);
        } else {
          add(tl, bl, tr);
          add(bl, br, tr);
        }
      } else if (count == 3) {
        if (tl < 0) add(bl, br, tr);
        if (tr < 0) add(tl, bl, br);
        if (bl < 0) add(tl, br, tr);
        if (br < 0) add(tl, bl, tr);
      }
    }
  }
  // Area-weighted normals (the cross product is twice the area), facing the camera.
  std::vector<Eigen::Vector3d> sum(scan.points.size(), Eigen::Vector3d::Zero());
  for (const Triangle& t : scan.triangles) {
    const Eigen::Vector3d a = scan.points[t[0]].cast<double>();
    const Eigen::Vector3d w =
        (scan.points[t[1]].cast<double>() - a).cross(scan.points[t[2]].cast<double>() - a);
    for (const std::uint32_t v : t) sum[v] += w;
  }
  scan.normals.resize(scan.points.size());
  for (std::size_t i = 0; i < n; ++i) {
    const std::int32_t p = pixel_to_point[i];
    if (p < 0) continue;
    const Eigen::Vector3f towards_camera = -image.direction[i];
    const double length = sum[p].norm();
    Eigen::Vector3f normal =
        length > 0 ? Eigen::Vector3f((sum[p] / length).cast<float>()) : image.normal[i];
    if (normal.dot(towards_camera) < 0) normal = -normal;
    scan.normals[p] = normal;
  }
  return scan;
}

}  // namespace mpuface::synth
