// Triangles for an organised point cloud: a depth image or a PCD file with HEIGHT > 1, whose
// points sit on a rows x cols pixel grid. Neighbouring valid pixels are joined, except across a
// depth jump or a silhouette: an edge longer than kGridEdgeFactor pixel footprints at its range
// from the sensor is left open (the footprint follows the range, so near and far parts of the
// image are judged alike).
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "mpuface/scan.hpp"

namespace mpuface::io {

inline constexpr std::uint32_t kNoPoint = std::numeric_limits<std::uint32_t>::max();
// An edge may be this many times the median neighbour distance, scaled to its range.
inline constexpr float kGridEdgeFactor = 4.0f;

// `index` holds rows * cols entries, row-major (row 0 at the top of the image, columns left to
// right): the point of each pixel, or kNoPoint. `sensor` is where the camera was, in the points'
// frame. A cell of four valid pixels is split along its shorter diagonal; each of its triangles,
// and the one triangle of a cell with three valid pixels, is kept when all of its edges pass
// and it has an area. The triangles are wound counter-clockwise as seen from the sensor.
std::vector<Triangle> triangulate_grid(std::span<const std::uint32_t> index, std::size_t rows,
                                       std::size_t cols, const std::vector<Eigen::Vector3f>& points,
                                       const Eigen::Vector3f& sensor);

}  // namespace mpuface::io
