// OpenCL launch costs on the selected device: an enqueue alone, and an enqueue + finish round
// trip. These set the budget for how often the matcher may go back to the host.
#include <benchmark/benchmark.h>

#include "cl/cl_error.hpp"
#include "cl/devices.hpp"
#include "cl/runtime.hpp"

namespace {

using namespace mpuface::cl;

struct Launch {
  Runtime runtime{select_device("")};
  ::cl::Kernel kernel = runtime.kernel("selftest.cl", "selftest_axpb_reduce");
  ::cl::Buffer x, y, partial;
  explicit Launch(cl_uint n) {
    x = ::cl::Buffer(runtime.context(), CL_MEM_READ_WRITE, n * sizeof(float));
    y = ::cl::Buffer(runtime.context(), CL_MEM_READ_WRITE, n * sizeof(float));
    partial = ::cl::Buffer(runtime.context(), CL_MEM_READ_WRITE, n / 64 * sizeof(float) + 64);
    kernel.setArg(0, x);
    kernel.setArg(1, 1.0f);
    kernel.setArg(2, 0.0f);
    kernel.setArg(3, n);
    kernel.setArg(4, y);
    kernel.setArg(5, partial);
    kernel.setArg(6, ::cl::Local(64 * sizeof(float)));
    enqueue(n);  // warm-up: PoCL compiles the work-group function on the first launch
    runtime.queue().finish();
  }
  void enqueue(cl_uint n) {
    check(runtime.queue().enqueueNDRangeKernel(kernel, ::cl::NullRange, ::cl::NDRange(n),
                                               ::cl::NDRange(64)),
          "clEnqueueNDRangeKernel", runtime.device().name);
  }
};

void BM_ClEnqueueOnly(benchmark::State& state) {
  Launch launch(64);
  for (auto _ : state) launch.enqueue(64);
  launch.runtime.queue().finish();
  state.SetLabel(launch.runtime.device().name);
}
BENCHMARK(BM_ClEnqueueOnly)->Unit(benchmark::kMicrosecond)->UseRealTime();

void BM_ClRoundTrip(benchmark::State& state) {
  const auto n = static_cast<cl_uint>(state.range(0));
  Launch launch(n);
  for (auto _ : state) {
    launch.enqueue(n);
    launch.runtime.queue().finish();
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * n);
  state.SetLabel(launch.runtime.device().name);
}
BENCHMARK(BM_ClRoundTrip)->Arg(64)->Arg(1 << 20)->Unit(benchmark::kMicrosecond)->UseRealTime();

}  // namespace
