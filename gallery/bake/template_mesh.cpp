#include "bake/template_mesh.hpp"

#include <array>
#include <unordered_map>

#include "bake/bake.hpp"

namespace mpuface {

namespace {

struct GridAccess {
  const TemplateGrid& g;
  // Value of grid sample (x, y, z) and its validity; false when its brick is not allocated.
  bool at(std::int64_t x, std::int64_t y, std::int64_t z, float& v, bool& valid) const {
    if (x < 0 || y < 0 || z < 0) return false;
    const std::int64_t bx = x >> MPU_BRICK_LOG2, by = y >> MPU_BRICK_LOG2, bz = z >> MPU_BRICK_LOG2;
    if (bx >= g.bricks[0] || by >= g.bricks[1] || bz >= g.bricks[2]) return false;
    const std::int32_t id = g.brick_index[static_cast<std::size_t>(
        bx + g.bricks[0] * (by + static_cast<std::int64_t>(g.bricks[1]) * bz))];
    if (id == MPU_EMPTY_BRICK) return false;
    const std::int64_t m = MPU_BRICK_DIM - 1;
    const std::size_t voxel =
        static_cast<std::size_t>((x & m) + MPU_BRICK_DIM * ((y & m) + MPU_BRICK_DIM * (z & m)));
    const std::size_t base = static_cast<std::size_t>(id);
    const std::int8_t code = g.codes[base * MPU_BRICK_VOXELS + voxel];
    v = code * g.scale_mm;
    valid = code != MPU_CODE_INVALID;
    return true;
  }
};

constexpr int kCorner[8][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0},
                               {0, 0, 1}, {1, 0, 1}, {0, 1, 1}, {1, 1, 1}};
constexpr int kEdge[12][2] = {{0, 1}, {2, 3}, {4, 5}, {6, 7}, {0, 2}, {1, 3},
                              {4, 6}, {5, 7}, {0, 4}, {1, 5}, {2, 6}, {3, 7}};

using Cell = std::pair<std::array<std::int64_t, 3>, std::array<float, 8>>;

// The vertex of cell (x, y, z): the mean of its sign-changing edges' crossings, in mm; false when
// the cell has a corner outside the band or an invalid one, or no sign change.
bool cell_vertex(const GridAccess& access, const TemplateGrid& grid, std::int64_t x, std::int64_t y,
                 std::int64_t z, std::array<float, 8>& v, Eigen::Vector3f& p) {
  bool ok = true, neg = false, pos = false;
  for (int c = 0; c < 8 && ok; ++c) {
    bool valid = false;
    ok = access.at(x + kCorner[c][0], y + kCorner[c][1], z + kCorner[c][2], v[c], valid) && valid &&
         std::abs(v[c]) < grid.band_mm;
    (v[c] < 0 ? neg : pos) = true;
  }
  if (!ok || !neg || !pos) return false;
  Eigen::Vector3f sum = Eigen::Vector3f::Zero();
  int crossings = 0;
  for (const auto& e : kEdge) {
    const float a = v[e[0]], b = v[e[1]];
    if ((a < 0) == (b < 0)) continue;
    const float t = a / (a - b);
    for (int d = 0; d < 3; ++d) {
      sum[d] += kCorner[e[0]][d] + t * (kCorner[e[1]][d] - kCorner[e[0]][d]);
    }
    ++crossings;
  }
  const Eigen::Vector3f local = sum / static_cast<float>(crossings);
  p = grid.origin + grid.voxel_mm * (Eigen::Vector3f(float(x), float(y), float(z)) + local);
  return true;
}

// Each sign-changing edge leaving a cell's first corner along +x, +y, +z is shared by four
// cells; their vertices make a quad, wound so that it faces the positive side.
template <class Key>
void connect_quads(const std::vector<Cell>& cells,
                   const std::unordered_map<std::int64_t, std::uint32_t>& vertex_of, const Key& key,
                   Scan& mesh) {
  for (const auto& [c, v] : cells) {
    const auto [x, y, z] = c;
    const int ends[3] = {1, 2, 4};  // corner at +x, +y, +z
    for (int axis = 0; axis < 3; ++axis) {
      const float a = v[0], b = v[ends[axis]];
      if ((a < 0) == (b < 0)) continue;
      const int u = (axis + 1) % 3, w = (axis + 2) % 3;
      std::array<std::int64_t, 3> q[4] = {{x, y, z}, {x, y, z}, {x, y, z}, {x, y, z}};
      q[1][u] -= 1;
      q[2][u] -= 1;
      q[2][w] -= 1;
      q[3][w] -= 1;
      std::uint32_t id[4];
      bool all = true;
      for (int k = 0; k < 4 && all; ++k) {
        const auto it = vertex_of.find(key(q[k][0], q[k][1], q[k][2]));
        all = it != vertex_of.end();
        if (all) id[k] = it->second;
      }
      if (!all) continue;
      if (a < 0) {  // inside at the edge's start: the surface faces +axis
        mesh.triangles.push_back({id[0], id[1], id[2]});
        mesh.triangles.push_back({id[0], id[2], id[3]});
      } else {
        mesh.triangles.push_back({id[0], id[2], id[1]});
        mesh.triangles.push_back({id[0], id[3], id[2]});
      }
    }
  }
}

}  // namespace

Scan template_mesh(const TemplateGrid& grid) {
  const GridAccess access{grid};
  const std::int64_t nx = std::int64_t{grid.bricks[0]} * MPU_BRICK_DIM;
  const std::int64_t ny = std::int64_t{grid.bricks[1]} * MPU_BRICK_DIM;
  const auto key = [&](std::int64_t x, std::int64_t y, std::int64_t z) {
    return x + nx * (y + ny * z);
  };
  Scan mesh;
  std::unordered_map<std::int64_t, std::uint32_t> vertex_of;
  std::vector<Cell> cells;  // cell corner values, kept per cell that got a vertex
  for (std::int64_t bz = 0; bz < grid.bricks[2]; ++bz) {
    for (std::int64_t by = 0; by < grid.bricks[1]; ++by) {
      for (std::int64_t bx = 0; bx < grid.bricks[0]; ++bx) {
        if (grid.brick_index[static_cast<std::size_t>(
                bx + grid.bricks[0] * (by + grid.bricks[1] * bz))] == MPU_EMPTY_BRICK) {
          continue;
        }
        for (int i = 0; i < MPU_BRICK_VOXELS; ++i) {
          const std::int64_t x = bx * MPU_BRICK_DIM + (i & (MPU_BRICK_DIM - 1)),
                             y = by * MPU_BRICK_DIM + ((i >> MPU_BRICK_LOG2) & (MPU_BRICK_DIM - 1)),
                             z = bz * MPU_BRICK_DIM + (i >> (2 * MPU_BRICK_LOG2));
          std::array<float, 8> v{};
          Eigen::Vector3f p;
          if (!cell_vertex(access, grid, x, y, z, v, p)) continue;
          vertex_of[key(x, y, z)] = static_cast<std::uint32_t>(mesh.points.size());
          mesh.points.push_back(p);
          cells.push_back({{x, y, z}, v});
        }
      }
    }
  }
  connect_quads(cells, vertex_of, key, mesh);
  mesh.normals.reserve(mesh.points.size());
  for (const Eigen::Vector3f& p : mesh.points) {
    const Eigen::Vector3f g = sample(grid, p).gradient;
    mesh.normals.push_back(g.norm() > 0 ? Eigen::Vector3f(g.normalized())
                                        : Eigen::Vector3f::UnitZ());
  }
  return mesh;
}

}  // namespace mpuface
