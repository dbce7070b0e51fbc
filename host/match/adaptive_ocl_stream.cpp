// The device arena from a source of templates, one held at a time (adaptive_ocl.hpp): what lets
// a large gallery go from the store to the device without every template's host copy, nor a host
// copy of the device index, at once.
#include <limits>
#include <string>
#include <vector>

#include "bake/arena.hpp"
#include "match/adaptive_ocl.hpp"
#include "mpuface/error.hpp"
#include "template_apron.h"

namespace mpuface {

OclTemplateArena::OclTemplateArena(cl::Runtime& runtime, std::size_t count,
                                   const std::function<Template(std::size_t)>& template_at) {
  constexpr std::size_t kMax = std::numeric_limits<std::uint32_t>::max();
  std::vector<ArenaHeader> headers;
  std::vector<float> inv_h;
  std::vector<std::vector<std::int32_t>> ids(count);  // brick -> device brick (-1: left out)
  headers.reserve(count);
  inv_h.reserve(count);
  std::size_t bricks = 0, cells = 0;
  // Pass 1: the sizes and which bricks the device keeps (apron_brick_ids).
  for (std::size_t i = 0; i < count; ++i) {
    const Template t = template_at(i);
    const TemplateGrid& g = t.grid;
    check_arena_grid(g, i);
    std::int32_t kept = 0;
    ids[i] = apron_brick_ids(g, kept);
    if (cells + g.brick_index.size() > kMax || bricks + std::size_t(kept) > kMax) {
      throw Error(ErrorKind::kUsage, "adaptive: gallery too large for 32-bit offsets");
    }
    headers.push_back(
        arena_header(g, static_cast<std::uint32_t>(cells), static_cast<std::uint32_t>(bricks)));
    // 1 / voxel_mm as sampler.cpp computes it (see the other constructor).
    inv_h.push_back(1.0f / g.voxel_mm);
    cells += g.brick_index.size();
    bricks += static_cast<std::size_t>(kept);
  }
  // Pass 2: each template's device index and kept bricks, aproned, straight into the mapped
  // device buffers.
  MappedBuffer apron = map_apron(runtime, bricks);
  MappedBuffer index = map_for_writing(runtime, cells * sizeof(std::int32_t), "brick index");
  auto* bricks_out = static_cast<std::int8_t*>(apron.data);
  auto* index_out = static_cast<std::int32_t*>(index.data);
  for (std::size_t i = 0; i < count; ++i) {
    const Template t = template_at(i);
    const ArenaHeader& h = headers[i];
    if (t.grid.brick_count() != ids[i].size() || t.grid.bricks[0] != h.bricks[0] ||
        t.grid.bricks[1] != h.bricks[1] || t.grid.bricks[2] != h.bricks[2]) {
      throw Error(ErrorKind::kInternal, "adaptive: template " + std::to_string(i) +
                                            " changed between the two passes over its source");
    }
    std::int32_t* cell = index_out + h.index_offset;
    for (const std::int32_t id : t.grid.brick_index) {
      *cell++ = id >= 0 ? ids[i][static_cast<std::size_t>(id)] : id;
    }
    write_apron_bricks(t.grid, ids[i], bricks_out + std::size_t{h.brick_offset} * MPU_APRON_STRIDE);
  }
  const std::size_t apron_bytes = apron.bytes, index_bytes = index.bytes;
  apron_ = unmap_written(runtime, apron);
  index_ = unmap_written(runtime, index);
  headers_ =
      ocl_upload(runtime, headers.data(), headers.size() * sizeof(ArenaHeader), "template headers");
  inv_h_ = ocl_upload(runtime, inv_h.data(), inv_h.size() * sizeof(float), "template voxel sizes");
  bytes_ = headers.size() * sizeof(ArenaHeader) + inv_h.size() * sizeof(float) + index_bytes +
           apron_bytes;
  count_ = count;
}

}  // namespace mpuface
