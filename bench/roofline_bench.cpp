// The device's ceilings for a roofline (kernels/roofline.cl): peak fp32 multiply-add rate and
// streaming read bandwidth, measured with clFinish inside the timed loop and the program built
// outside it. docs/benchmarks.md places the ICP kernel (BM_OclIcp1toN) against them.
#include <benchmark/benchmark.h>

#include <algorithm>

#include "cl/cl_error.hpp"
#include "cl/devices.hpp"
#include "cl/runtime.hpp"

namespace {

using namespace mpuface::cl;

void finish_launch(Runtime& rt, ::cl::Kernel& k, std::size_t global, std::size_t local) {
  check(rt.queue().enqueueNDRangeKernel(k, ::cl::NullRange, ::cl::NDRange(global),
                                        ::cl::NDRange(local)),
        "clEnqueueNDRangeKernel(roofline)", rt.device().name);
  check(rt.queue().finish(), "clFinish(roofline)", rt.device().name);
}

// Arg: multiply-adds a chain. Work-items: 64 a compute unit x 64 (a CPU core runs its work-groups
// one after another, a GPU needs thousands in flight).
void BM_RooflinePeakFlops(benchmark::State& state) {
  Runtime rt(select_device(""));
  const int iterations = static_cast<int>(state.range(0));
  const std::size_t local = 64;
  const std::size_t global = local * 64 * std::max(1u, rt.device().compute_units);
  ::cl::Buffer out(rt.context(), CL_MEM_WRITE_ONLY, global * sizeof(float));
  ::cl::Kernel k = rt.kernel("roofline.cl", "peak_mad");
  k.setArg(0, out);
  k.setArg(1, iterations);
  finish_launch(rt, k, global, local);  // warm-up: the driver finishes compiling here
  for (auto _ : state) finish_launch(rt, k, global, local);
  const double flops = static_cast<double>(global) * iterations * 8 * 8 * 2;  // chains, lanes
  using C = benchmark::Counter;
  state.counters["GFLOP/s"] = C(flops * 1e-9, C::kIsIterationInvariantRate);
  state.counters["compute_units"] = rt.device().compute_units;
  state.SetLabel(rt.device().name);
}
BENCHMARK(BM_RooflinePeakFlops)->Arg(1 << 12)->Unit(benchmark::kMillisecond)->UseRealTime();

// Arg: MiB read (well beyond the last-level cache).
void BM_RooflineReadBandwidth(benchmark::State& state) {
  Runtime rt(select_device(""));
  const std::size_t bytes = static_cast<std::size_t>(state.range(0)) << 20;
  const std::size_t local = 64;
  const std::size_t groups = 16 * std::max(1u, rt.device().compute_units);
  const std::size_t per_group = bytes / 16 / groups;  // float4s a work-group
  ::cl::Buffer in(rt.context(), CL_MEM_READ_ONLY, groups * per_group * 16);
  ::cl::Buffer out(rt.context(), CL_MEM_WRITE_ONLY, groups * local * sizeof(float));
  {  // touch every page once (a CPU device's buffer is host memory, first touched here)
    const float zero = 0.0f;
    check(rt.queue().enqueueFillBuffer(in, zero, 0, groups * per_group * 16), "clEnqueueFillBuffer",
          rt.device().name);
  }
  ::cl::Kernel k = rt.kernel("roofline.cl", "stream_read");
  k.setArg(0, in);
  k.setArg(1, static_cast<cl_uint>(per_group));
  k.setArg(2, out);
  finish_launch(rt, k, groups * local, local);
  for (auto _ : state) finish_launch(rt, k, groups * local, local);
  using C = benchmark::Counter;
  state.counters["GB/s"] =
      C(static_cast<double>(groups * per_group * 16) * 1e-9, C::kIsIterationInvariantRate);
  state.SetLabel(rt.device().name);
}
BENCHMARK(BM_RooflineReadBandwidth)->Arg(512)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
