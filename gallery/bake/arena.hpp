// All templates of a gallery packed for one device buffer: the brick indices, codes and
// validity masks of every template back to back, and a header table with each template's grid
// and offsets. Matching uploads these arrays as they are.
#pragma once

#include <cstdint>
#include <vector>

#include "bake/template.hpp"

namespace mpuface {

// Plain-old-data, 16-byte aligned fields, mirrored by a struct in the kernels.
struct ArenaHeader {
  float origin[3];
  float voxel_mm;
  std::int32_t bricks[3];
  float scale_mm;
  std::uint32_t index_offset;  // into TemplateArena::brick_index (entries)
  std::uint32_t brick_offset;  // added to every brick id of this template (bricks)
  float band_mm;
  std::uint32_t reserved;
};
static_assert(sizeof(ArenaHeader) == 48, "ArenaHeader must match the kernels' layout");

struct TemplateArena {
  std::vector<ArenaHeader> headers;
  std::vector<std::int32_t> brick_index;  // ids are local to their template; add brick_offset
  std::vector<std::int8_t> codes;         // all bricks, MPU_BRICK_VOXELS each
  std::vector<std::uint8_t> valid;        // all bricks, MPU_BRICK_MASK_BYTES each
  std::size_t bytes() const {
    return headers.size() * sizeof(ArenaHeader) + brick_index.size() * 4 + codes.size() +
           valid.size();
  }
};

TemplateArena pack_arena(const std::vector<const TemplateGrid*>& grids);

}  // namespace mpuface
