#include "grid_mesh.hpp"

#include <algorithm>

#include <Eigen/Geometry>

namespace mpuface::io {

namespace {

class EdgeTest {
 public:
  EdgeTest(const std::vector<Eigen::Vector3f>& points, const Eigen::Vector3f& sensor)
      : points_(points), range_(points.size()) {
    for (std::size_t i = 0; i < points.size(); ++i) range_[i] = (points[i] - sensor).norm();
  }

  // Length over mean range of the edge (a, b): its angular size seen from the sensor; negative
  // when both ends sit on the sensor.
  float ratio(std::uint32_t a, std::uint32_t b) const {
    const float range = 0.5f * (range_[a] + range_[b]);
    return range > 0 ? (points_[a] - points_[b]).norm() / range : -1.0f;
  }

  void set_limit(float limit) { limit_ = limit; }
  bool ok(std::uint32_t a, std::uint32_t b) const {
    const float r = ratio(a, b);
    return r >= 0 && r <= limit_;
  }

  bool triangle_ok(const Triangle& t) const {
    if (!ok(t[0], t[1]) || !ok(t[1], t[2]) || !ok(t[2], t[0])) return false;
    const Eigen::Vector3f& a = points_[t[0]];
    return (points_[t[1]] - a).cross(points_[t[2]] - a).squaredNorm() > 0;
  }

 private:
  const std::vector<Eigen::Vector3f>& points_;
  std::vector<float> range_;
  float limit_ = 0;
};

// The median angular size of the edges between horizontal and vertical neighbours, or -1.
float median_ratio(std::span<const std::uint32_t> index, std::size_t rows, std::size_t cols,
                   const EdgeTest& test) {
  std::vector<float> ratios;
  for (std::size_t r = 0; r < rows; ++r) {
    for (std::size_t c = 0; c < cols; ++c) {
      const std::uint32_t a = index[r * cols + c];
      if (a == kNoPoint) continue;
      const std::uint32_t right = c + 1 < cols ? index[r * cols + c + 1] : kNoPoint;
      const std::uint32_t down = r + 1 < rows ? index[(r + 1) * cols + c] : kNoPoint;
      for (const std::uint32_t b : {right, down}) {
        if (b == kNoPoint) continue;
        const float ratio = test.ratio(a, b);
        if (ratio >= 0) ratios.push_back(ratio);
      }
    }
  }
  if (ratios.empty()) return -1.0f;
  const auto middle = ratios.begin() + static_cast<std::ptrdiff_t>(ratios.size() / 2);
  std::nth_element(ratios.begin(), middle, ratios.end());
  return *middle;
}

// The triangles of the cell whose top-left pixel is (r, c).
void cell_triangles(std::span<const std::uint32_t> index, std::size_t r, std::size_t c,
                    std::size_t cols, const EdgeTest& test, std::vector<Triangle>& out) {
  // a b    a = (r, c), b = (r, c+1); rows grow downward, columns to the right
  // d e    d = (r+1, c), e = (r+1, c+1)
  const std::uint32_t a = index[r * cols + c];
  const std::uint32_t b = index[r * cols + c + 1];
  const std::uint32_t d = index[(r + 1) * cols + c];
  const std::uint32_t e = index[(r + 1) * cols + c + 1];
  const int valid = (a != kNoPoint) + (b != kNoPoint) + (d != kNoPoint) + (e != kNoPoint);
  Triangle candidates[2];
  int n = 0;
  if (valid == 4) {
    if (test.ratio(b, d) <= test.ratio(a, e)) {
      candidates[n++] = {a, d, b};
      candidates[n++] = {b, d, e};
    } else {
      candidates[n++] = {a, d, e};
      candidates[n++] = {a, e, b};
    }
  } else if (valid == 3) {
    if (a == kNoPoint) candidates[n++] = {b, d, e};
    if (b == kNoPoint) candidates[n++] = {a, d, e};
    if (d == kNoPoint) candidates[n++] = {a, e, b};
    if (e == kNoPoint) candidates[n++] = {a, d, b};
  }
  for (int i = 0; i < n; ++i) {
    if (test.triangle_ok(candidates[i])) out.push_back(candidates[i]);
  }
}

}  // namespace

std::vector<Triangle> triangulate_grid(std::span<const std::uint32_t> index, std::size_t rows,
                                       std::size_t cols, const std::vector<Eigen::Vector3f>& points,
                                       const Eigen::Vector3f& sensor) {
  std::vector<Triangle> triangles;
  if (rows < 2 || cols < 2 || index.size() != rows * cols) return triangles;
  EdgeTest test(points, sensor);
  const float median = median_ratio(index, rows, cols, test);
  if (median < 0) return triangles;
  test.set_limit(kGridEdgeFactor * median);
  for (std::size_t r = 0; r + 1 < rows; ++r) {
    for (std::size_t c = 0; c + 1 < cols; ++c) cell_triangles(index, r, c, cols, test, triangles);
  }
  // The grid's own winding faces the sensor when columns run to its right and rows downward; a
  // mirrored grid (columns to the left) is turned round, so that every triangle faces it.
  double facing = 0;
  for (const Triangle& t : triangles) {
    const Eigen::Vector3f& p = points[t[0]];
    const Eigen::Vector3f normal = (points[t[1]] - p).cross(points[t[2]] - p);
    facing += static_cast<double>(normal.dot(sensor - p));
  }
  if (facing < 0) {
    for (Triangle& t : triangles) std::swap(t[1], t[2]);
  }
  return triangles;
}

}  // namespace mpuface::io
