// Packing templates into one arena (see arena.hpp): grids back to back in the order given, brick
// ids kept local to their template, offsets in the headers.
#include "bake/arena.hpp"

#include <limits>
#include <string>

#include "mpuface/error.hpp"

namespace mpuface {

ArenaHeader arena_header(const TemplateGrid& g, std::uint32_t index_offset,
                         std::uint32_t brick_offset) {
  ArenaHeader h{};
  for (int a = 0; a < 3; ++a) {
    h.origin[a] = g.origin[a];
    h.bricks[a] = g.bricks[a];
  }
  h.voxel_mm = g.voxel_mm;
  h.scale_mm = g.scale_mm;
  h.band_mm = g.band_mm;
  h.index_offset = index_offset;
  h.brick_offset = brick_offset;
  h.reserved = 0;
  return h;
}

void check_arena_grid(const TemplateGrid& g, std::size_t item) {
  const std::size_t cells = static_cast<std::size_t>(g.bricks[0]) *
                            static_cast<std::size_t>(g.bricks[1]) *
                            static_cast<std::size_t>(g.bricks[2]);
  if (g.brick_index.size() != cells || g.codes.size() % MPU_BRICK_VOXELS != 0) {
    throw Error(ErrorKind::kUsage,
                "pack_arena: template " + std::to_string(item) + " has inconsistent sizes");
  }
}

TemplateArena pack_arena(const std::vector<const TemplateGrid*>& grids, bool with_codes) {
  TemplateArena arena;
  std::size_t index_total = 0, brick_total = 0;
  for (std::size_t i = 0; i < grids.size(); ++i) {
    const TemplateGrid* g = grids[i];
    if (g == nullptr) {
      throw Error(ErrorKind::kUsage, "pack_arena: template " + std::to_string(i) + " is null");
    }
    check_arena_grid(*g, i);
    index_total += g->brick_index.size();
    brick_total += g->brick_count();
  }
  constexpr std::size_t kMax = std::numeric_limits<std::uint32_t>::max();
  if (index_total > kMax || brick_total > kMax) {
    throw Error(ErrorKind::kUsage, "pack_arena: gallery too large for 32-bit offsets");
  }

  arena.headers.reserve(grids.size());
  arena.brick_index.reserve(index_total);
  if (with_codes) arena.codes.reserve(brick_total * MPU_BRICK_VOXELS);
  std::size_t bricks = 0;
  for (const TemplateGrid* g : grids) {
    arena.headers.push_back(arena_header(*g, static_cast<std::uint32_t>(arena.brick_index.size()),
                                         static_cast<std::uint32_t>(bricks)));
    bricks += g->brick_count();
    arena.brick_index.insert(arena.brick_index.end(), g->brick_index.begin(), g->brick_index.end());
    if (with_codes) arena.codes.insert(arena.codes.end(), g->codes.begin(), g->codes.end());
  }
  return arena;
}

}  // namespace mpuface
