#include "cl/selftest.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>
#include <vector>

#include "cl/cl_error.hpp"
#include "cl/runtime.hpp"
#include "core/clock.hpp"
#include "mpuface/error.hpp"

namespace mpuface::cl {

namespace {

using Clock = std::chrono::steady_clock;

SelfTestResult run(const DeviceInfo& device, const SelfTestSettings& settings) {
  SelfTestResult result;
  Runtime runtime(device);
  result.build_ms = runtime.program("selftest.cl").build_ms;
  ::cl::Kernel kernel = runtime.kernel("selftest.cl", "selftest_axpb_reduce");

  std::size_t local = 64;
  cl_int err = CL_SUCCESS;
  const auto kernel_wg = kernel.getWorkGroupInfo<CL_KERNEL_WORK_GROUP_SIZE>(device.device, &err);
  check(err, "clGetKernelWorkGroupInfo", device.name);
  while (local > 1 && (local > kernel_wg || local > device.max_work_group_size)) local /= 2;

  const cl_uint n = settings.elements;
  const std::size_t groups = (n + local - 1) / local;
  std::mt19937 rng(settings.seed);
  std::uniform_real_distribution<float> uniform(-1.0f, 1.0f);
  std::vector<float> x(n);
  for (float& v : x) v = uniform(rng);
  const float a = 1.5f;
  const float b = -0.25f;

  const auto t0 = Clock::now();
  ::cl::Buffer dx(runtime.context(), CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, n * sizeof(float),
                  x.data(), &err);
  check(err, "clCreateBuffer(x)", device.name);
  ::cl::Buffer dy(runtime.context(), CL_MEM_WRITE_ONLY, n * sizeof(float), nullptr, &err);
  check(err, "clCreateBuffer(y)", device.name);
  ::cl::Buffer dp(runtime.context(), CL_MEM_WRITE_ONLY, groups * sizeof(float), nullptr, &err);
  check(err, "clCreateBuffer(partial)", device.name);
  kernel.setArg(0, dx);
  kernel.setArg(1, a);
  kernel.setArg(2, b);
  kernel.setArg(3, n);
  kernel.setArg(4, dy);
  kernel.setArg(5, dp);
  kernel.setArg(6, ::cl::Local(local * sizeof(float)));
  check(runtime.queue().enqueueNDRangeKernel(kernel, ::cl::NullRange, ::cl::NDRange(groups * local),
                                             ::cl::NDRange(local)),
        "clEnqueueNDRangeKernel(selftest_axpb_reduce)", device.name);
  std::vector<float> y(n);
  std::vector<float> partial(groups);
  check(runtime.queue().enqueueReadBuffer(dy, CL_FALSE, 0, n * sizeof(float), y.data()),
        "clEnqueueReadBuffer(y)", device.name);
  check(runtime.queue().enqueueReadBuffer(dp, CL_TRUE, 0, groups * sizeof(float), partial.data()),
        "clEnqueueReadBuffer(partial)", device.name);
  result.ms = ms_since(t0);

  // CPU reference: y exactly as fma computes it; group sums in double, with a bound on the
  // float rounding of a tree reduction (log2(local) additions, each within 2^-24 relative).
  std::size_t bad = 0;
  for (cl_uint i = 0; i < n; ++i) {
    const float expect = std::fma(a, x[i], b);
    const double rel = std::fabs(y[i] - expect) / std::max(1e-30, std::fabs(double(expect)));
    if (y[i] != expect && rel > 1e-6) ++bad;
    result.max_rel_error = std::max(result.max_rel_error, y[i] == expect ? 0.0 : rel);
  }
  for (std::size_t g = 0; g < groups; ++g) {
    double sum = 0, magnitude = 0;
    for (std::size_t i = g * local; i < std::min<std::size_t>(n, (g + 1) * local); ++i) {
      const double v = std::fma(a, x[i], b);
      sum += v;
      magnitude += std::fabs(v);
    }
    const double tolerance = magnitude * 1e-6 + 1e-30;
    if (std::fabs(partial[g] - sum) > tolerance) ++bad;
  }
  result.pass = bad == 0;
  result.detail = result.pass ? std::to_string(n) + " elements, " + std::to_string(groups) +
                                    " work-groups of " + std::to_string(local) + " agree"
                              : std::to_string(bad) + " values differ from the CPU reference";
  return result;
}

}  // namespace

SelfTestResult run_selftest(const DeviceInfo& device, const SelfTestSettings& settings) {
  try {
    return run(device, settings);
  } catch (const Error& e) {
    SelfTestResult failed;
    failed.detail = e.what();
    return failed;
  }
}

}  // namespace mpuface::cl
