// OpenCL runtime: device choice, embedded sources, program cache, build errors and the self-test.
// Tests that run kernels do so on every OpenCL device present.
#include <cstdlib>

#include "cl/cl_error.hpp"
#include "cl/devices.hpp"
#include "cl/kernel_sources.hpp"
#include "cl/runtime.hpp"
#include "cl/selftest.hpp"
#include "test_util.hpp"

namespace mpuface::cl {
namespace {

using mpuface::testing::expect_error;

std::vector<DeviceInfo> fake_devices() {
  std::vector<DeviceInfo> d(3);
  d[0].index = 0, d[0].platform = "Vendor X", d[0].name = "Accel", d[0].type = DeviceType::kOther;
  d[1].index = 1, d[1].platform = "Portable Computing Language", d[1].name = "pthread-haswell",
  d[1].type = DeviceType::kCpu;
  d[2].index = 2, d[2].platform = "NVIDIA CUDA", d[2].name = "NVIDIA H100",
  d[2].type = DeviceType::kGpu;
  return d;
}

struct EnvGuard {
  explicit EnvGuard(const char* value) {
    if (const char* old = std::getenv("MPUFACE_OPENCL_DEVICE")) saved = old, had = true;
    if (value)
      setenv("MPUFACE_OPENCL_DEVICE", value, 1);
    else
      unsetenv("MPUFACE_OPENCL_DEVICE");
  }
  ~EnvGuard() {
    if (had)
      setenv("MPUFACE_OPENCL_DEVICE", saved.c_str(), 1);
    else
      unsetenv("MPUFACE_OPENCL_DEVICE");
  }
  std::string saved;
  bool had = false;
};

TEST(ClDevices, DefaultPrefersGpuThenPocl) {
  EnvGuard env(nullptr);
  auto devices = fake_devices();
  EXPECT_EQ(select_device(devices, "").index, 2);
  devices.pop_back();
  EXPECT_EQ(select_device(devices, "").index, 1);
  devices.pop_back();
  EXPECT_EQ(select_device(devices, "").index, 0);
}

TEST(ClDevices, SpecByIndexNameAndEnvironment) {
  EnvGuard env("h100");
  const auto devices = fake_devices();
  EXPECT_EQ(select_device(devices, "1").index, 1);
  EXPECT_EQ(select_device(devices, "PTHREAD").index, 1);
  EXPECT_EQ(select_device(devices, "portable").index, 1);
  EXPECT_EQ(select_device(devices, "").index, 2);  // from MPUFACE_OPENCL_DEVICE
  expect_error([&] { select_device(devices, "7"); }, ErrorKind::kNoDevice,
               "index 7 does not exist");
  expect_error([&] { select_device(devices, "99999999999999"); }, ErrorKind::kNoDevice,
               "does not exist");
  expect_error([&] { select_device(devices, "radeon"); }, ErrorKind::kNoDevice,
               "no OpenCL device matches 'radeon'");
}

TEST(ClSources, IncludesAreInlinedOnce) {
  const std::string source = assemble_source("selftest.cl");
  EXPECT_NE(source.find("#define MPU_DEVICE_IS_GPU"), std::string::npos);
  EXPECT_EQ(source.find("#include \"mpu_config.h\""), std::string::npos);
  EXPECT_NE(source.find("selftest_axpb_reduce"), std::string::npos);
  expect_error([] { assemble_source("missing.cl"); }, ErrorKind::kInternal, "not embedded");
}

TEST(ClErrors, NamesCodeCallAndDevice) {
  expect_error([] { check(CL_OUT_OF_RESOURCES, "clEnqueueNDRangeKernel", "gpu0"); },
               ErrorKind::kOpenCl,
               "clEnqueueNDRangeKernel failed with CL_OUT_OF_RESOURCES (-5) on device 'gpu0'");
  EXPECT_STREQ(error_name(CL_BUILD_PROGRAM_FAILURE), "CL_BUILD_PROGRAM_FAILURE");
}

class EveryDevice : public ::testing::TestWithParam<int> {
 protected:
  DeviceInfo device() const { return list_devices().at(static_cast<std::size_t>(GetParam())); }
};

TEST_P(EveryDevice, SelfTestMatchesCpuReference) {
  const SelfTestResult r = run_selftest(device(), SelfTestSettings{.elements = 100003, .seed = 7});
  EXPECT_TRUE(r.pass) << r.detail;
  EXPECT_LE(r.max_rel_error, 1e-6);
}

TEST_P(EveryDevice, ProgramsAreCachedWithDeviceOptions) {
  Runtime runtime(device());
  const BuiltProgram& a = runtime.program("selftest.cl");
  const BuiltProgram& b = runtime.program("selftest.cl");
  EXPECT_EQ(&a, &b);
  EXPECT_EQ(a.options.find("-DMPU_WG_SIZE="), std::string::npos) << "read by no kernel";
  EXPECT_NE(a.options.find("-DMPU_DEVICE_IS_GPU="), std::string::npos);
  const BuiltProgram& c = runtime.program("selftest.cl", "-DMPU_EXTRA=1");
  EXPECT_NE(&a, &c);
}

TEST_P(EveryDevice, BuildFailureCarriesTheBuildLog) {
  Runtime runtime(device());
  expect_error(
      [&] {
        ProgramCache::instance().get_source(runtime.context(), runtime.device(), "broken.cl",
                                            "__kernel void k(__global float* x) { x[0] = y; }");
      },
      ErrorKind::kOpenCl, "--- build log for");
}

std::vector<int> device_indices() {
  std::vector<int> out;
  try {
    for (const DeviceInfo& d : list_devices()) out.push_back(d.index);
  } catch (const Error&) {
  }
  return out;
}

INSTANTIATE_TEST_SUITE_P(Cl, EveryDevice, ::testing::ValuesIn(device_indices()));
GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(EveryDevice);

}  // namespace
}  // namespace mpuface::cl
