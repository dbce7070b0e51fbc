// Writes a template in version 1 of the template format (8^3 bricks, a dense int32 index, a
// validity bit mask a brick), as builds before version 2 stored it, for the tests that read
// older templates: from a current grid, every voxel on the same lattice, invalid voxels as a
// clear bit over a junk code. Version 1 allocated bricks that held no valid voxel: so does this.
#pragma once

#include <cstdint>
#include <string>

#include "bake/template.hpp"

namespace mpuface::testing {

inline void put_le(std::string& out, std::uint64_t v, int bytes) {
  for (int i = 0; i < bytes; ++i) out.push_back(static_cast<char>(v >> (8 * i)));
}

inline std::string serialize_template_v1(const Template& t) {
  const TemplateGrid& g = t.grid;
  const std::string v2 = serialize_template(t);
  const std::size_t grid_v2 = 24 + 12 + 4 + g.brick_count() * (4 + MPU_BRICK_VOXELS);
  const std::string meta = v2.substr(20 + grid_v2);
  constexpr int kOld = 8, kSplit = kOld / MPU_BRICK_DIM;
  std::string payload = v2.substr(20, 24);  // voxel, band, scale, origin
  int old[3];
  for (int a = 0; a < 3; ++a) {
    old[a] = (g.bricks[a] + kSplit - 1) / kSplit;
    put_le(payload, static_cast<std::uint32_t>(old[a]), 4);
  }
  auto code = [&](int x, int y, int z, bool& valid) -> std::int8_t {
    valid = false;
    const int d = MPU_BRICK_DIM;
    if (x >= d * g.bricks[0] || y >= d * g.bricks[1] || z >= d * g.bricks[2]) return 0;
    const int id = g.brick_index[static_cast<std::size_t>(
        x / d + g.bricks[0] * (y / d + g.bricks[1] * (z / d)))];
    if (id < 0) return 0;
    const std::int8_t c = g.codes[static_cast<std::size_t>(id) * MPU_BRICK_VOXELS + x % d +
                                  d * (y % d + d * (z % d))];
    valid = c != MPU_CODE_INVALID;
    return valid ? c : std::int8_t{77};
  };
  std::string index, codes, masks;
  std::uint32_t count = 0;
  for (int bz = 0; bz < old[2]; ++bz) {
    for (int by = 0; by < old[1]; ++by) {
      for (int bx = 0; bx < old[0]; ++bx) {
        bool any_brick = false;  // a 4^3 brick of this 8^3 one is allocated
        for (int s = 0; s < kSplit * kSplit * kSplit; ++s) {
          const int x = bx * kSplit + s % kSplit, y = by * kSplit + s / kSplit % kSplit,
                    z = bz * kSplit + s / (kSplit * kSplit);
          any_brick =
              any_brick ||
              (x < g.bricks[0] && y < g.bricks[1] && z < g.bricks[2] &&
               g.brick_index[static_cast<std::size_t>(x + g.bricks[0] * (y + g.bricks[1] * z))] >=
                   0);
        }
        if (!any_brick) {
          put_le(index, 0xFFFFFFFFu, 4);
          continue;
        }
        put_le(index, count++, 4);
        std::uint8_t mask[64] = {};
        for (int v = 0; v < 512; ++v) {
          bool valid = false;
          codes.push_back(static_cast<char>(
              code(bx * kOld + v % kOld, by * kOld + v / kOld % kOld, bz * kOld + v / 64, valid)));
          if (valid) mask[v >> 3] = static_cast<std::uint8_t>(mask[v >> 3] | (1u << (v & 7)));
        }
        masks.append(reinterpret_cast<const char*>(mask), 64);
      }
    }
  }
  payload += index;
  put_le(payload, count, 4);
  payload += codes + masks + meta;
  std::string out = "MPUT";
  put_le(out, 1, 4);
  put_le(out, payload.size(), 8);
  put_le(out, crc32(payload), 4);
  return out + payload;
}

}  // namespace mpuface::testing
