// The template arena in device buffers and the sampler kernel (adaptive_ocl.hpp).
#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include "bake/arena.hpp"
#include "cl/cl_error.hpp"
#include "match/adaptive_ocl.hpp"
#include "mpuface/error.hpp"
#include "template_apron.h"

namespace mpuface {
namespace {

template <class T>
::cl::Buffer upload(cl::Runtime& runtime, const std::vector<T>& v, const char* what) {
  return ocl_upload(runtime, v.data(), v.size() * sizeof(T), what);
}

}  // namespace

MappedBuffer map_for_writing(cl::Runtime& runtime, std::size_t bytes, const char* what) {
  MappedBuffer m;
  m.bytes = std::max<std::size_t>(bytes, 4);  // OpenCL has no empty buffers
  const std::string& device = runtime.device().name;
  if (m.bytes > runtime.device().max_alloc_bytes) {
    throw Error(ErrorKind::kOpenCl, std::string("adaptive: ") + what + " needs " +
                                        std::to_string(m.bytes) + " bytes in one buffer; device '" +
                                        device + "' allows " +
                                        std::to_string(runtime.device().max_alloc_bytes));
  }
  cl_int err = CL_SUCCESS;
  m.buffer = ::cl::Buffer(runtime.context(), CL_MEM_READ_ONLY, m.bytes, nullptr, &err);
  cl::check(err, (std::string("clCreateBuffer(") + what + ")").c_str(), device);
  m.data = runtime.queue().enqueueMapBuffer(m.buffer, CL_TRUE, CL_MAP_WRITE_INVALIDATE_REGION, 0,
                                            m.bytes, nullptr, nullptr, &err);
  cl::check(err, (std::string("clEnqueueMapBuffer(") + what + ")").c_str(), device);
  return m;
}

::cl::Buffer unmap_written(cl::Runtime& runtime, MappedBuffer& m) {
  const std::string& device = runtime.device().name;
  cl::check(runtime.queue().enqueueUnmapMemObject(m.buffer, m.data), "clEnqueueUnmapMemObject",
            device);
  cl::check(runtime.queue().finish(), "clFinish (after an unmap)", device);
  m.data = nullptr;
  return m.buffer;
}

MappedBuffer map_apron(cl::Runtime& runtime, std::size_t bricks) {
  MappedBuffer m = map_for_writing(runtime, (bricks + 1) * MPU_APRON_STRIDE, "aproned bricks");
  auto* data = static_cast<std::int8_t*>(m.data);
  std::fill(data + bricks * MPU_APRON_STRIDE, data + m.bytes,
            static_cast<std::int8_t>(MPU_APRON_INVALID));
  return m;
}

::cl::Buffer ocl_upload(cl::Runtime& runtime, const void* data, std::size_t bytes,
                        const char* what) {
  const cl::DeviceInfo& device = runtime.device();
  if (bytes > device.max_alloc_bytes) {
    throw Error(ErrorKind::kOpenCl, std::string("adaptive: ") + what + " needs " +
                                        std::to_string(bytes) + " bytes in one buffer; device '" +
                                        device.name + "' allows " +
                                        std::to_string(device.max_alloc_bytes));
  }
  // OpenCL has no empty buffers: an empty array becomes one zero word.
  const std::uint32_t zero = 0;
  cl_int err = CL_SUCCESS;
  ::cl::Buffer buffer(runtime.context(), CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR,
                      bytes > 0 ? bytes : sizeof(zero), const_cast<void*>(bytes > 0 ? data : &zero),
                      &err);
  cl::check(err, (std::string("clCreateBuffer(") + what + ")").c_str(), device.name);
  return buffer;
}

OclTemplateArena::OclTemplateArena(cl::Runtime& runtime,
                                   const std::vector<const TemplateGrid*>& grids, bool mirror)
    : mirror_(mirror) {
  // Checks the grids (null, inconsistent sizes); the codes are copied only for the mirror.
  TemplateArena arena = pack_arena(grids, mirror);
  // 1 / voxel_mm exactly as sampler.cpp computes it: a device's float division may be off by
  // an ulp or two (OpenCL allows 2.5 ulp), the sampler's grid coordinates must not be.
  std::vector<float> inv_h(grids.size());
  for (std::size_t i = 0; i < grids.size(); ++i) inv_h[i] = 1.0f / grids[i]->voxel_mm;
  // The device keeps only the bricks some sample can read (apron_brick_ids): its own brick ids,
  // index and brick offsets. The mirror sampler (tests) reads the arena as packed.
  const auto n = static_cast<std::ptrdiff_t>(grids.size());
  std::vector<std::vector<std::int32_t>> ids(grids.size());
  std::vector<std::int32_t> kept(grids.size(), 0);
#pragma omp parallel for schedule(dynamic, 16)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    const auto item = static_cast<std::size_t>(i);
    ids[item] = apron_brick_ids(*grids[item], kept[item]);
  }
  std::vector<ArenaHeader> headers = arena.headers;
  std::vector<std::int32_t> index = mirror ? arena.brick_index : std::move(arena.brick_index);
  std::size_t bricks = 0;
  for (std::size_t i = 0; i < grids.size(); ++i) {
    headers[i].brick_offset = static_cast<std::uint32_t>(bricks);
    bricks += static_cast<std::size_t>(kept[i]);
    const std::size_t cells = grids[i]->brick_index.size();
    for (std::size_t c = 0; c < cells; ++c) {
      std::int32_t& id = index[arena.headers[i].index_offset + c];
      if (id >= 0) id = ids[i][static_cast<std::size_t>(id)];
    }
  }
  // Aproned bricks in device order (template i's bricks start at its device header's
  // brick_offset), plus one brick of padding so that a masked-out lane may read brick 0 of any
  // template. They are written straight into the mapped device buffer (no host copy of the whole
  // gallery; on PoCL the map is the buffer itself).
  MappedBuffer apron = map_apron(runtime, bricks);
  auto* apron_data = static_cast<std::int8_t*>(apron.data);
#pragma omp parallel for schedule(dynamic, 16)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    const auto item = static_cast<std::size_t>(i);
    write_apron_bricks(*grids[item], ids[item],
                       apron_data + std::size_t{headers[item].brick_offset} * MPU_APRON_STRIDE);
  }
  const std::size_t apron_bytes = apron.bytes;
  apron_ = unmap_written(runtime, apron);
  headers_ = upload(runtime, headers, "template headers");
  inv_h_ = upload(runtime, inv_h, "template voxel sizes");
  index_ = upload(runtime, index, "brick index");
  bytes_ = headers.size() * sizeof(ArenaHeader) + inv_h.size() * sizeof(float) +
           index.size() * sizeof(std::int32_t) + apron_bytes;
  if (mirror) {
    mirror_headers_ = upload(runtime, arena.headers, "template headers (mirror)");
    mirror_index_ = upload(runtime, arena.brick_index, "brick index (mirror)");
    codes_ = upload(runtime, arena.codes, "brick codes");
    bytes_ += arena.headers.size() * sizeof(ArenaHeader) +
              arena.brick_index.size() * sizeof(std::int32_t) + arena.codes.size();
  }
  count_ = grids.size();
}

void OclTemplateArena::set_apron_args(::cl::Kernel& kernel, cl_uint first) const {
  kernel.setArg(first + 0, headers_);
  kernel.setArg(first + 1, inv_h_);
  kernel.setArg(first + 2, index_);
  kernel.setArg(first + 3, apron_);
}

void OclTemplateArena::set_mirror_args(::cl::Kernel& kernel, cl_uint first) const {
  if (!mirror_) {
    throw Error(ErrorKind::kInternal, "adaptive: arena uploaded without the mirror bricks");
  }
  kernel.setArg(first + 0, mirror_headers_);
  kernel.setArg(first + 1, inv_h_);
  kernel.setArg(first + 2, mirror_index_);
  kernel.setArg(first + 3, codes_);
}

namespace {

const char* sampler_kernel(OclSamplerKind kind) {
  switch (kind) {
    case OclSamplerKind::kApron:
      return "sample_points_apron";
    case OclSamplerKind::kLanes:
      return "sample_points_lanes";
    case OclSamplerKind::kMirror:
      break;
  }
  return "sample_points";
}

constexpr int kSamplerLanes = 16;  // MPU_LANES that sample_points.cl is built with

}  // namespace

OclSampler::OclSampler(cl::Runtime& runtime, OclSamplerKind kind) : runtime_(runtime), kind_(kind) {
  cl_int err = CL_SUCCESS;
  // -w: PoCL warns that float16 arguments of its builtins change the ABI without AVX-512.
  const std::string options = "-w -DMPU_LANES=" + std::to_string(kSamplerLanes);
  kernel_ = ::cl::Kernel(runtime.program("sample_points.cl", options).program, sampler_kernel(kind),
                         &err);
  cl::check(err, "clCreateKernel(sample_points)", runtime.device().name);
}

void OclSampler::set_points(const std::vector<Eigen::Vector3f>& points) {
  std::vector<cl_float4> packed(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    packed[i] = {{points[i].x(), points[i].y(), points[i].z(), 0.0f}};
  }
  points_ = upload(runtime_, packed, "sample points");
  cl_int err = CL_SUCCESS;
  const std::size_t n = std::max<std::size_t>(1, points.size());
  out_ = ::cl::Buffer(runtime_.context(), CL_MEM_WRITE_ONLY, n * sizeof(cl_float4), nullptr, &err);
  cl::check(err, "clCreateBuffer(samples)", runtime_.device().name);
  out_valid_ =
      ::cl::Buffer(runtime_.context(), CL_MEM_WRITE_ONLY, n * sizeof(cl_int), nullptr, &err);
  cl::check(err, "clCreateBuffer(sample validity)", runtime_.device().name);
  count_ = points.size();
}

void OclSampler::run(const OclTemplateArena& arena, std::size_t item) {
  if (item >= arena.size()) {
    throw Error(ErrorKind::kUsage, "sample_points: template " + std::to_string(item) +
                                       " out of range (" + std::to_string(arena.size()) + ")");
  }
  if (count_ == 0) return;
  cl_uint a = 4;
  if (kind_ == OclSamplerKind::kMirror) {
    arena.set_mirror_args(kernel_, 0);
  } else {
    arena.set_apron_args(kernel_, 0);
  }
  kernel_.setArg(a++, static_cast<cl_uint>(item));
  kernel_.setArg(a++, points_);
  kernel_.setArg(a++, static_cast<cl_uint>(count_));
  kernel_.setArg(a++, out_);
  kernel_.setArg(a++, out_valid_);
  constexpr std::size_t kLocal = 64;
  const std::size_t per_item = kind_ == OclSamplerKind::kLanes ? kSamplerLanes : 1;
  const std::size_t items = (count_ + per_item - 1) / per_item;
  const std::size_t global = (items + kLocal - 1) / kLocal * kLocal;
  const std::string& device = runtime_.device().name;
  cl::check(runtime_.queue().enqueueNDRangeKernel(kernel_, ::cl::NullRange, ::cl::NDRange(global),
                                                  ::cl::NDRange(kLocal)),
            "clEnqueueNDRangeKernel(sample_points)", device);
  cl::check(runtime_.queue().finish(), "clFinish(sample_points)", device);
}

std::vector<TemplateSample> OclSampler::read() const {
  std::vector<TemplateSample> out(count_);
  if (count_ == 0) return out;
  std::vector<cl_float4> values(count_);
  std::vector<cl_int> valid(count_);
  const std::string& device = runtime_.device().name;
  cl::check(runtime_.queue().enqueueReadBuffer(out_, CL_TRUE, 0, count_ * sizeof(cl_float4),
                                               values.data()),
            "clEnqueueReadBuffer(samples)", device);
  cl::check(runtime_.queue().enqueueReadBuffer(out_valid_, CL_TRUE, 0, count_ * sizeof(cl_int),
                                               valid.data()),
            "clEnqueueReadBuffer(sample validity)", device);
  for (std::size_t i = 0; i < count_; ++i) {
    out[i].value = values[i].s[0];
    out[i].gradient = Eigen::Vector3f(values[i].s[1], values[i].s[2], values[i].s[3]);
    out[i].valid = valid[i] != 0;
  }
  return out;
}

std::vector<TemplateSample> OclSampler::sample(const OclTemplateArena& arena, std::size_t item,
                                               const std::vector<Eigen::Vector3f>& points) {
  set_points(points);
  run(arena, item);
  return read();
}

}  // namespace mpuface
