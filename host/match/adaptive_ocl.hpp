// The OpenCL side of the "adaptive" matcher: the template arena in device buffers, the
// sampler kernel (kernels/sample_points.cl, for the oracle tests and the benchmarks) and the
// batched ICP kernel (kernels/icp_batch.cl: the whole ICP loop of many pairs in one launch).
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "bake/bake.hpp"
#include "cl/runtime.hpp"
#include "match/matcher.hpp"

namespace mpuface {

// Knobs of kernels/icp_batch.cl, all compile-time options; 0 = by device type, as measured
// (bench/ocl_match_bench.cpp): on a CPU one work-item a pair with MPU_LANES SIMD lanes, on a
// GPU many one-point work-items a pair.
struct OclIcpTuning {
  // Work-items per pair, a power of two (clamped to the device). 0: CPU 1, GPU 128.
  int local_size = 0;
  // Points a work-item samples at once: 1, 4, 8 or 16. 0: CPU 16, GPU 1.
  int lanes = 0;
  // Lane groups a work-item keeps in flight (lanes > 1; lanes x blocks <= 64). 0: 1.
  int blocks = 0;
};

// The device id of each of a grid's bricks (-1: no cell based in it has 8 valid corners, so it
// is left out) and their count.
std::vector<std::int32_t> apron_brick_ids(const TemplateGrid& grid, std::int32_t& count);
// Writes the aproned bricks of one grid (template_apron.h) to out[apron_id * MPU_APRON_STRIDE]:
// the brick's codes and its +x, +y, +z neighbours' first layer, and MPU_APRON_INVALID where a
// neighbour is empty or beyond the grid.
void write_apron_bricks(const TemplateGrid& grid, const std::vector<std::int32_t>& apron_id,
                        std::int8_t* out);

// Every template of a gallery packed with pack_arena and uploaded once (read-only buffers): the
// headers, 1 / voxel_mm, the brick index and the aproned bricks the ICP kernel samples, and
// with `mirror` also the plain 4^3 codes (for the mirror sampler's oracle test).
class OclTemplateArena {
 public:
  OclTemplateArena() = default;
  // Throws Error(kUsage) for a null or inconsistent grid, Error(kOpenCl) for a failed upload
  // (with the bytes asked and what the device allows in one buffer).
  OclTemplateArena(cl::Runtime& runtime, const std::vector<const TemplateGrid*>& grids,
                   bool mirror = false);
  // The same device arena from a thread-safe source of templates (Matcher::prepare_streamed),
  // holding one template a thread at a time (adaptive_ocl_stream.cpp): a first pass over the
  // source for the sizes and which bricks the device keeps, a second writing the device index
  // and the bricks into mapped buffers; templates in parallel. A source's error is rethrown as
  // it was (the lowest item's); Error(kInternal) where a template changes between the passes.
  OclTemplateArena(cl::Runtime& runtime, std::size_t count,
                   const std::function<Template(std::size_t)>& template_at);

  std::size_t size() const { return count_; }   // templates
  std::size_t bytes() const { return bytes_; }  // device bytes of all buffers
  // Kernel arguments first .. first + 3: headers, 1 / voxel_mm, brick index, aproned bricks.
  void set_apron_args(::cl::Kernel& kernel, cl_uint first) const;
  // Kernel arguments first .. first + 3: headers, 1 / voxel_mm, brick index, codes.
  void set_mirror_args(::cl::Kernel& kernel, cl_uint first) const;

 private:
  ::cl::Buffer headers_, inv_h_, index_, apron_, mirror_headers_, mirror_index_, codes_;
  std::size_t count_ = 0, bytes_ = 0;
  bool mirror_ = false;
};

enum class OclSamplerKind {
  kMirror,  // sample_points: template_sample.h on the plain bricks (needs a `mirror` arena)
  kApron,   // sample_points_apron: the ICP kernel's one-point sampler
  kLanes,   // sample_points_lanes: the ICP kernel's 8-lane sampler
};

// kernels/sample_points.cl: one template sampled at many points.
class OclSampler {
 public:
  OclSampler(cl::Runtime& runtime, OclSamplerKind kind = OclSamplerKind::kMirror);
  void set_points(const std::vector<Eigen::Vector3f>& points);  // uploads them once
  // Samples template `item` at the uploaded points: one launch, then clFinish.
  void run(const OclTemplateArena& arena, std::size_t item);
  std::vector<TemplateSample> read() const;  // the samples of the last run
  std::vector<TemplateSample> sample(const OclTemplateArena& arena, std::size_t item,
                                     const std::vector<Eigen::Vector3f>& points);

 private:
  cl::Runtime& runtime_;
  OclSamplerKind kind_;
  ::cl::Kernel kernel_;
  ::cl::Buffer points_, out_, out_valid_;
  std::size_t count_ = 0;
};

// kernels/icp_batch.cl built for one device and local size.
class OclIcpKernel {
 public:
  OclIcpKernel(cl::Runtime& runtime, const OclIcpTuning& tuning);
  std::size_t local_size() const { return local_; }
  int lanes() const { return lanes_; }
  int blocks() const { return blocks_; }
  // Runs every pair in one launch and converts the outputs into results (pose, statistics,
  // histogram, score). Pairs must name existing probes and templates (checked by the caller).
  std::vector<MatchResult> run(const OclTemplateArena& arena,
                               const std::vector<const Scan*>& probes,
                               const std::vector<MatchPair>& pairs,
                               const IcpSettings& settings) const;

 private:
  cl::Runtime& runtime_;
  std::size_t local_ = 0;
  int lanes_ = 1;
  int blocks_ = 1;
  mutable ::cl::Kernel kernel_;
};

// A read-only device buffer of `bytes` bytes mapped for writing (on PoCL the map is the buffer
// itself: no host copy of the gallery); unmap_written returns it ready for the kernels.
// Error(kOpenCl) naming `what` past the device's largest allocation.
struct MappedBuffer {
  ::cl::Buffer buffer;
  void* data = nullptr;
  std::size_t bytes = 0;
};
MappedBuffer map_for_writing(cl::Runtime& runtime, std::size_t bytes, const char* what);
::cl::Buffer unmap_written(cl::Runtime& runtime, MappedBuffer& m);
// The buffer of `bricks` aproned bricks and one of padding (MPU_APRON_INVALID, so that a
// masked-out lane may read brick 0 of any template), mapped.
MappedBuffer map_apron(cl::Runtime& runtime, std::size_t bricks);

// A read-only device copy of `bytes` bytes at `data` (one word when empty: OpenCL has no empty
// buffers). Error(kOpenCl) naming `what` when the upload fails or exceeds the device's largest
// allocation.
::cl::Buffer ocl_upload(cl::Runtime& runtime, const void* data, std::size_t bytes,
                        const char* what);

// The "adaptive" matcher with explicit tuning (benchmarks); make_adaptive_ocl_matcher(options)
// in matchers.hpp uses the defaults.
std::unique_ptr<Matcher> make_adaptive_ocl_matcher(const MatcherOptions& options,
                                                   const OclIcpTuning& tuning);

}  // namespace mpuface
