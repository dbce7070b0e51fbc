// One launch of kernels/icp_batch.cl for a whole batch of (probe, template) pairs: probes packed
// back to back (planes of x, y, z, nx, ny, nz floats, a (first, count) range each), the pairs
// (probe, template, initial pose as float 3x4), the tolerance schedule computed here
// (tolerance_at, the host loop's own), one NDRange of a work-group a pair, one clFinish, one read
// of all results.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <limits>
#include <string>

#include <Eigen/Geometry>

#include "cl/cl_error.hpp"
#include "match/adaptive_ocl.hpp"
#include "match/matchers.hpp"
#include "mpu_abi.h"
#include "mpuface/error.hpp"

namespace mpuface {
namespace {

constexpr std::size_t kRecord = MPU_ICP_RECORD;  // words before the histogram (mpu_abi.h)
// The kernel argument is the struct itself: its layout must be the OpenCL compiler's.
static_assert(sizeof(MpuIcpParams) == 44 && offsetof(MpuIcpParams, min_inliers) == 20 &&
                  offsetof(MpuIcpParams, per_bin) == 36 &&
                  offsetof(MpuIcpParams, weight_alignment) == 40,
              "MpuIcpParams: 4-byte fields without padding, as OpenCL C lays them out");
constexpr std::size_t kTerms = MPU_ICP_TERMS;
// Zero points past the last probe in each plane: a work-item's lanes x blocks may read past a
// probe's end (masked out) and must stay inside the buffer.
constexpr std::size_t kPlanePad = 64;

// The largest float not above x: a float d passes d <= T exactly when it passes d <= x in
// double, so the device rejects the same distances as the host loop does.
float float_at_most(double x) {
  float f = static_cast<float>(x);
  if (static_cast<double>(f) > x) f = std::nextafter(f, -std::numeric_limits<float>::infinity());
  return f;
}

// Bytes of __local memory the kernel needs for `local` work-items (its static arrays).
std::size_t static_local_bytes(std::size_t local) {
  return (kTerms * local + local) * sizeof(float) + 12 * sizeof(float) + 3 * sizeof(int);
}

std::size_t pow2_floor(std::size_t n) {
  std::size_t p = 1;
  while (p * 2 <= n) p *= 2;
  return p;
}

template <class T>
::cl::Buffer upload(cl::Runtime& runtime, const std::vector<T>& v, const char* what) {
  return ocl_upload(runtime, v.data(), v.size() * sizeof(T), what);
}

}  // namespace

OclIcpKernel::OclIcpKernel(cl::Runtime& runtime, const OclIcpTuning& tuning) : runtime_(runtime) {
  const cl::DeviceInfo& device = runtime.device();
  const bool gpu = device.type == cl::DeviceType::kGpu;
  // Measured with bench/ocl_match_bench.cpp (PoCL 3.1, 2-core EPYC Zen 1, CPU ns a point-eval):
  // one work-item a pair, 16 lanes, 1 block: 14.7-15.0; 8 lanes 16.5-17.8; 4 lanes 19.9;
  // 2 or 4 work-items of 8-16 lanes +1-4%; 16 or 64 one-point work-items ~62 (barriers and
  // the reduction tree over work-items that PoCL runs one after the other). A GPU wants a few
  // warps of one-point work-items a group instead.
  lanes_ = tuning.lanes > 0 ? tuning.lanes : (gpu ? 1 : 16);
  blocks_ = lanes_ == 1 ? 1 : (tuning.blocks > 0 ? tuning.blocks : 1);
  if ((lanes_ != 1 && lanes_ != 4 && lanes_ != 8 && lanes_ != 16) || blocks_ < 1 ||
      lanes_ * blocks_ > static_cast<int>(kPlanePad)) {
    throw Error(
        ErrorKind::kUsage,
        "adaptive: lanes must be 1, 4, 8 or 16 and lanes x blocks <= " + std::to_string(kPlanePad) +
            " (not " + std::to_string(lanes_) + " x " + std::to_string(blocks_) + ")");
  }
  std::size_t local =
      tuning.local_size > 0 ? static_cast<std::size_t>(tuning.local_size) : (gpu ? 128 : 1);
  local = pow2_floor(std::min(local, std::max<std::size_t>(1, device.max_work_group_size)));
  // Leave room for a 256-bin histogram next to the reduction arrays.
  while (local > 1 && static_local_bytes(local) + 256 * sizeof(cl_uint) > device.local_mem_bytes) {
    local /= 2;
  }
  for (;;) {
    const std::string options = "-DMPU_ICP_WG=" + std::to_string(local) +
                                " -DMPU_LANES=" + std::to_string(lanes_) +
                                " -DMPU_BLOCKS=" + std::to_string(blocks_) +
                                // PoCL warns that float16 arguments of its builtins change the
                                // ABI without AVX-512: true and harmless inside one kernel.
                                " -w";
    cl_int err = CL_SUCCESS;
    ::cl::Kernel kernel(runtime.program("icp_batch.cl", options).program, "icp_batch", &err);
    cl::check(err, "clCreateKernel(icp_batch)", device.name);
    const auto fits = kernel.getWorkGroupInfo<CL_KERNEL_WORK_GROUP_SIZE>(device.device, &err);
    cl::check(err, "clGetKernelWorkGroupInfo(icp_batch)", device.name);
    if (fits >= local || local == 1) {
      kernel_ = kernel;
      local_ = local;
      return;
    }
    local = pow2_floor(fits);  // the compiled kernel allows fewer work-items (registers)
  }
}

namespace {

// Probes back to back in planes x, y, z, nx, ny, nz, w (structure of arrays: a work-item's lanes
// load consecutive points at once), each plane padded by kPlanePad so that the lanes past a
// probe's last point stay inside the buffer. A probe without normals gets zero normals (unused
// by the SDF-gradient normal). w is each point's HeightWeighting weight (1 when it is off), and
// total_weight each probe's sum of them (the denominator of the weighted inlier fraction).
struct PackedProbes {
  std::size_t plane = 0;         // the length of each plane
  std::vector<float> planes;     // 7 planes
  std::vector<cl_uint2> ranges;  // probe i: (first point, points)
  std::vector<double> total_weight;
};

PackedProbes pack_probes(const std::vector<const Scan*>& probes, const HeightWeighting& weighting) {
  std::size_t total = 0;
  for (const Scan* p : probes) total += p ? p->points.size() : 0;
  if (total > std::numeric_limits<cl_uint>::max() - kPlanePad) {
    throw Error(ErrorKind::kUsage, "adaptive: " + std::to_string(total) +
                                       " probe points in one batch (32-bit offsets)");
  }
  PackedProbes out;
  out.plane = total + kPlanePad;
  const std::size_t plane = out.plane;
  out.planes.assign(plane * 7, 0.0f);
  out.ranges.assign(probes.size(), cl_uint2{{0, 0}});
  out.total_weight.assign(probes.size(), 0.0);
  std::size_t first = 0;
  for (std::size_t p = 0; p < probes.size(); ++p) {
    if (!probes[p]) continue;
    const Scan& s = *probes[p];
    out.ranges[p] = {{static_cast<cl_uint>(first), static_cast<cl_uint>(s.points.size())}};
    for (std::size_t i = 0; i < s.points.size(); ++i) {
      for (int a = 0; a < 3; ++a) {
        out.planes[a * plane + first + i] = s.points[i][a];
        if (s.has_normals()) out.planes[(3 + a) * plane + first + i] = s.normals[i][a];
      }
      const float w = static_cast<float>(weighting.at(s.points[i].y()));
      out.planes[6 * plane + first + i] = w;
      out.total_weight[p] += w;  // of the float the kernel sums, so a perfect match gives 1
    }
    first += s.points.size();
  }
  return out;
}

// Per pair: (probe, item) and the initial pose as 12 floats (R row-major, then t).
struct PairInputs {
  std::vector<cl_int2> ids;
  std::vector<float> initial;
};

PairInputs pair_inputs(const std::vector<MatchPair>& pairs) {
  PairInputs out;
  out.ids.resize(pairs.size());
  out.initial.resize(pairs.size() * 12);
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    out.ids[i] = {{static_cast<cl_int>(pairs[i].probe), static_cast<cl_int>(pairs[i].item)}};
    const Eigen::Matrix3d r = pairs[i].initial.linear();
    const Eigen::Vector3d t = pairs[i].initial.translation();
    for (int a = 0; a < 3; ++a) {
      for (int b = 0; b < 3; ++b) out.initial[i * 12 + a * 3 + b] = static_cast<float>(r(a, b));
      out.initial[i * 12 + 9 + a] = static_cast<float>(t[a]);
    }
  }
  return out;
}

// The schedule T_k of every iteration, rounded down to float (never a wider tolerance).
std::vector<float> tolerance_schedule(const IcpSettings& settings) {
  std::vector<float> tolerances(static_cast<std::size_t>(std::max(settings.max_iterations, 1)));
  for (std::size_t k = 0; k < tolerances.size(); ++k) {
    tolerances[k] = float_at_most(tolerance_at(settings, static_cast<int>(k)));
  }
  return tolerances;
}

MpuIcpParams icp_params(const IcpSettings& settings, std::size_t plane, int bins) {
  MpuIcpParams prm{};
  prm.plane = static_cast<mpu_u32>(plane);
  prm.max_iterations = std::max(settings.max_iterations, 0);
  prm.schedule_iterations = settings.schedule_iterations;
  prm.min_translation = static_cast<float>(settings.min_translation_mm);
  prm.min_rotation = static_cast<float>(settings.min_rotation_rad);
  prm.min_inliers = static_cast<mpu_u32>(std::min<std::size_t>(settings.min_inliers, 0xffffffffu));
  prm.probe_normal = settings.normal == CorrespondenceNormal::kProbeNormal ? 1 : 0;
  prm.tolerance_end = float_at_most(settings.tolerance_end_mm);
  prm.bins = bins;
  prm.per_bin = static_cast<float>(bins / std::max(settings.histogram_max_mm, 1e-12));
  prm.weight_alignment = settings.weighting.alignment ? 1 : 0;
  return prm;
}

// One pair's output record (mpu_abi.h) as a MatchResult; `points`: the probe's point count.
MatchResult decode_record(const cl_uint* rec, std::size_t stride, const MatchPair& pair,
                          std::size_t points, double total_weight, bool weighted_score) {
  const auto word = [rec](std::size_t k) {
    float f;
    std::memcpy(&f, rec + k, sizeof(f));
    return static_cast<double>(f);
  };
  MatchResult r;
  r.iterations = static_cast<int>(rec[MPU_REC_ITERATIONS]);
  r.converged = rec[MPU_REC_CONVERGED] != 0;
  r.pose = pair.initial;  // unmoved when no step was taken
  if (r.iterations > 0) {
    Eigen::Matrix3d rot;
    for (int u = 0; u < 3; ++u) {
      for (int v = 0; v < 3; ++v) rot(u, v) = word(MPU_REC_POSE + u * 3 + v);
      r.pose.translation()[u] = word(MPU_REC_POSE + 9 + u);
    }
    r.pose.linear() = Eigen::Quaterniond(rot).normalized().matrix();
  }
  r.inliers = rec[MPU_REC_INLIERS];
  r.inlier_fraction =
      points == 0 ? 0.0 : static_cast<double>(r.inliers) / static_cast<double>(points);
  r.histogram.assign(rec + kRecord, rec + stride);
  if (r.inliers > 0) {
    const double count = static_cast<double>(r.inliers);
    r.mse_mm2 = word(MPU_REC_SUM_D2) / count;
    r.mean_mm = word(MPU_REC_SUM_ABS) / count;
    r.sd_mm = std::sqrt(std::max(0.0, r.mse_mm2 - r.mean_mm * r.mean_mm));
  }
  r.weighted_fraction = r.inlier_fraction;
  r.weighted_mse_mm2 = r.mse_mm2;
  if (weighted_score) {
    const double sum_w = word(MPU_REC_SUM_W);
    // The device sums in float: a match of every point may round a hair past 1.
    r.weighted_fraction = total_weight > 0 ? std::min(1.0, sum_w / total_weight) : 0.0;
    r.weighted_mse_mm2 = sum_w > 0 ? word(MPU_REC_SUM_WD2) / sum_w : 0.0;
  }
  r.score = match_score(r);
  return r;
}

}  // namespace

std::vector<MatchResult> OclIcpKernel::run(const OclTemplateArena& arena,
                                           const std::vector<const Scan*>& probes,
                                           const std::vector<MatchPair>& pairs,
                                           const IcpSettings& settings) const {
  if (pairs.empty()) return {};
  const cl::DeviceInfo& device = runtime_.device();
  const int bins = std::max(settings.histogram_bins, 1);
  const std::size_t hist_bytes = static_cast<std::size_t>(bins) * sizeof(cl_uint);
  if (static_local_bytes(local_) + hist_bytes > device.local_mem_bytes) {
    throw Error(ErrorKind::kUsage, "adaptive: " + std::to_string(bins) +
                                       " histogram bins do not fit the local memory of '" +
                                       device.name + "' (" +
                                       std::to_string(device.local_mem_bytes) + " bytes)");
  }
  const PackedProbes packed = pack_probes(probes, settings.weighting);
  const PairInputs inputs = pair_inputs(pairs);
  const ::cl::Buffer d_probe = upload(runtime_, packed.planes, "probe points");
  const ::cl::Buffer d_ranges = upload(runtime_, packed.ranges, "probe ranges");
  const ::cl::Buffer d_ids = upload(runtime_, inputs.ids, "pairs");
  const ::cl::Buffer d_initial = upload(runtime_, inputs.initial, "initial poses");
  const ::cl::Buffer d_tol = upload(runtime_, tolerance_schedule(settings), "tolerances");
  const std::size_t stride = kRecord + static_cast<std::size_t>(bins);
  std::vector<cl_uint> out(pairs.size() * stride);
  cl_int err = CL_SUCCESS;
  const ::cl::Buffer d_out(runtime_.context(), CL_MEM_WRITE_ONLY, out.size() * sizeof(cl_uint),
                           nullptr, &err);
  cl::check(err, "clCreateBuffer(icp results)", device.name);

  arena.set_apron_args(kernel_, 0);
  cl_uint a = 4;
  kernel_.setArg(a++, d_probe);
  kernel_.setArg(a++, d_ranges);
  kernel_.setArg(a++, d_ids);
  kernel_.setArg(a++, d_initial);
  kernel_.setArg(a++, d_tol);
  kernel_.setArg(a++, icp_params(settings, packed.plane, bins));
  kernel_.setArg(a++, d_out);
  kernel_.setArg(a++, ::cl::Local(hist_bytes));
  ::cl::CommandQueue& queue = runtime_.queue();
  cl::check(queue.enqueueNDRangeKernel(kernel_, ::cl::NullRange,
                                       ::cl::NDRange(pairs.size() * local_), ::cl::NDRange(local_)),
            "clEnqueueNDRangeKernel(icp_batch)", device.name);
  cl::check(queue.finish(), "clFinish(icp_batch)", device.name);
  cl::check(queue.enqueueReadBuffer(d_out, CL_TRUE, 0, out.size() * sizeof(cl_uint), out.data()),
            "clEnqueueReadBuffer(icp results)", device.name);

  std::vector<MatchResult> results(pairs.size());
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    results[i] = decode_record(out.data() + i * stride, stride, pairs[i],
                               probes[pairs[i].probe]->points.size(),
                               packed.total_weight[pairs[i].probe], settings.weighting.score);
  }
  return results;
}

}  // namespace mpuface
