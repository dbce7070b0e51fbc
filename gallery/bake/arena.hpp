// All templates of a gallery packed for one device buffer: the brick indices and codes of every
// template back to back, and a header table with each template's grid
// and offsets. Matching uploads these arrays as they are.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "bake/template.hpp"
#include "mpu_abi.h"

namespace mpuface {

// One template's header, the struct the kernels read (kernels/mpu_abi.h declares it for both).
using ArenaHeader = ::MpuArenaHeader;
static_assert(sizeof(ArenaHeader) == 48, "ArenaHeader must match the kernels' layout");
static_assert(offsetof(ArenaHeader, voxel_mm) == 12 && offsetof(ArenaHeader, bricks) == 16 &&
                  offsetof(ArenaHeader, scale_mm) == 28 &&
                  offsetof(ArenaHeader, index_offset) == 32 &&
                  offsetof(ArenaHeader, brick_offset) == 36 && offsetof(ArenaHeader, band_mm) == 40,
              "every field at the offset an OpenCL compiler gives it (4-byte fields, no padding)");

struct TemplateArena {
  std::vector<ArenaHeader> headers;
  std::vector<std::int32_t> brick_index;  // ids are local to their template; add brick_offset
  std::vector<std::int8_t> codes;         // all bricks, MPU_BRICK_VOXELS each
  std::size_t bytes() const {
    return headers.size() * sizeof(ArenaHeader) + brick_index.size() * 4 + codes.size();
  }
};

// Template `g`'s header with its offsets into the arena's index and bricks.
ArenaHeader arena_header(const TemplateGrid& g, std::uint32_t index_offset,
                         std::uint32_t brick_offset);
// Error(kUsage) naming template `item` where its index and codes disagree with its brick grid.
void check_arena_grid(const TemplateGrid& g, std::size_t item);

// with_codes false leaves `codes` empty (the headers' brick offsets still count every brick):
// the OpenCL arena writes its own brick copy and needs only the headers and the index.
TemplateArena pack_arena(const std::vector<const TemplateGrid*>& grids, bool with_codes = true);

}  // namespace mpuface
