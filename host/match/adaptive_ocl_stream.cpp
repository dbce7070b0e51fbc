// The device arena from a source of templates, one held at a time (adaptive_ocl.hpp): what lets
// a large gallery go from the store to the device without every template's host copy, nor a host
// copy of the device index, at once.
#include <exception>
#include <limits>
#include <string>
#include <vector>

#include "bake/arena.hpp"
#include "match/adaptive_ocl.hpp"
#include "mpuface/error.hpp"
#include "template_apron.h"

namespace mpuface {

namespace {

// The first item's error, as it was thrown (its kind: a store's damaged template stays kParse).
void rethrow_first(const std::vector<std::exception_ptr>& errors) {
  for (const std::exception_ptr& e : errors) {
    if (e) std::rethrow_exception(e);
  }
}

}  // namespace

OclTemplateArena::OclTemplateArena(cl::Runtime& runtime, std::size_t count,
                                   const std::function<Template(std::size_t)>& template_at) {
  constexpr std::size_t kMax = std::numeric_limits<std::uint32_t>::max();
  std::vector<ArenaHeader> headers(count);
  std::vector<float> inv_h(count);
  std::vector<std::vector<std::int32_t>> ids(count);  // brick -> device brick (-1: left out)
  std::vector<std::size_t> cells(count), kept(count);
  // Pass 1, templates in parallel: their sizes and the bricks the device keeps.
  const auto n = static_cast<std::ptrdiff_t>(count);
  std::vector<std::exception_ptr> errors(count);
#pragma omp parallel for schedule(dynamic, 8)
  for (std::ptrdiff_t k = 0; k < n; ++k) {
    const auto i = static_cast<std::size_t>(k);
    try {
      const Template t = template_at(i);
      check_arena_grid(t.grid, i);
      std::int32_t kept_here = 0;
      ids[i] = apron_brick_ids(t.grid, kept_here);
      kept[i] = static_cast<std::size_t>(kept_here);
      cells[i] = t.grid.brick_index.size();
      headers[i] = arena_header(t.grid, 0, 0);
      // 1 / voxel_mm as sampler.cpp computes it (see the other constructor).
      inv_h[i] = 1.0f / t.grid.voxel_mm;
    } catch (...) {
      errors[i] = std::current_exception();  // rethrown below: an exception cannot leave OpenMP
    }
  }
  rethrow_first(errors);
  // The offsets, in item order.
  std::size_t bricks = 0, cell_total = 0;
  for (std::size_t i = 0; i < count; ++i) {
    if (cell_total + cells[i] > kMax || bricks + kept[i] > kMax) {
      throw Error(ErrorKind::kUsage, "adaptive: gallery too large for 32-bit offsets");
    }
    headers[i].index_offset = static_cast<std::uint32_t>(cell_total);
    headers[i].brick_offset = static_cast<std::uint32_t>(bricks);
    cell_total += cells[i];
    bricks += kept[i];
  }
  // Pass 2, in parallel: each template's device index and kept bricks, aproned, straight into
  // the mapped device buffers (each template writes its own ranges).
  MappedBuffer apron = map_apron(runtime, bricks);
  MappedBuffer index = map_for_writing(runtime, cell_total * sizeof(std::int32_t), "brick index");
  auto* bricks_out = static_cast<std::int8_t*>(apron.data);
  auto* index_out = static_cast<std::int32_t*>(index.data);
#pragma omp parallel for schedule(dynamic, 8)
  for (std::ptrdiff_t k = 0; k < n; ++k) {
    const auto i = static_cast<std::size_t>(k);
    try {
      const Template t = template_at(i);
      const ArenaHeader& h = headers[i];
      if (t.grid.brick_count() != ids[i].size() || t.grid.brick_index.size() != cells[i] ||
          t.grid.bricks[0] != h.bricks[0] || t.grid.bricks[1] != h.bricks[1] ||
          t.grid.bricks[2] != h.bricks[2]) {
        throw Error(ErrorKind::kInternal, "adaptive: template " + std::to_string(i) +
                                              " changed between the two passes over its source");
      }
      std::int32_t* cell = index_out + h.index_offset;
      for (const std::int32_t id : t.grid.brick_index) {
        *cell++ = id >= 0 ? ids[i][static_cast<std::size_t>(id)] : id;
      }
      write_apron_bricks(t.grid, ids[i],
                         bricks_out + std::size_t{h.brick_offset} * MPU_APRON_STRIDE);
    } catch (...) {
      errors[i] = std::current_exception();
    }
  }
  const std::size_t apron_bytes = apron.bytes, index_bytes = index.bytes;
  apron_ = unmap_written(runtime, apron);
  index_ = unmap_written(runtime, index);
  rethrow_first(errors);
  headers_ =
      ocl_upload(runtime, headers.data(), headers.size() * sizeof(ArenaHeader), "template headers");
  inv_h_ = ocl_upload(runtime, inv_h.data(), inv_h.size() * sizeof(float), "template voxel sizes");
  bytes_ = headers.size() * sizeof(ArenaHeader) + inv_h.size() * sizeof(float) + index_bytes +
           apron_bytes;
  count_ = count;
}

}  // namespace mpuface
