#include "cl/runtime.hpp"

#include <algorithm>
#include <chrono>

#include <spdlog/spdlog.h>

#include "cl/cl_error.hpp"
#include "cl/kernel_sources.hpp"
#include "mpuface/error.hpp"

namespace mpuface::cl {

namespace {

std::string all_build_logs(const ::cl::Program& program) {
  std::string out;
  cl_int err = CL_SUCCESS;
  const auto logs = program.getBuildInfo<CL_PROGRAM_BUILD_LOG>(&err);
  for (const auto& [device, log] : logs) {
    out += "\n--- build log for '" + device.getInfo<CL_DEVICE_NAME>() + "' ---\n" + log;
  }
  return out;
}

}  // namespace

std::string device_build_options(const DeviceInfo& device) {
  // Only what a kernel reads (kernels/mpu_config.h holds the defaults of every such option).
  std::string options = "-cl-std=CL1.2";
  options += " -DMPU_DEVICE_IS_GPU=" + std::to_string(device.type == DeviceType::kGpu ? 1 : 0);
  return options;
}

ProgramCache& ProgramCache::instance() {
  static ProgramCache cache;
  return cache;
}

const BuiltProgram& ProgramCache::get(const ::cl::Context& context, const DeviceInfo& device,
                                      const std::string& file, const std::string& extra_options) {
  const std::string label = "kernels/" + file;
  {
    std::string options = device_build_options(device);
    if (!extra_options.empty()) options += " " + extra_options;
    std::lock_guard<std::mutex> lock(mutex_);
    const auto it = programs_.find(Key{context(), device.device(), label, options});
    if (it != programs_.end()) return *it->second;  // skip assembling the source again
  }
  return get_source(context, device, label, assemble_source(file), extra_options);
}

const BuiltProgram& ProgramCache::get_source(const ::cl::Context& context, const DeviceInfo& device,
                                             const std::string& label, const std::string& source,
                                             const std::string& extra_options) {
  std::string options = device_build_options(device);
  if (!extra_options.empty()) options += " " + extra_options;
  const Key key{context(), device.device(), label, options};
  std::lock_guard<std::mutex> lock(mutex_);
  if (auto it = programs_.find(key); it != programs_.end()) return *it->second;

  auto built = std::make_unique<BuiltProgram>();
  built->options = options;
  cl_int err = CL_SUCCESS;
  built->program = ::cl::Program(context, source, false, &err);
  check(err, "clCreateProgramWithSource", device.name);
  const auto t0 = std::chrono::steady_clock::now();
  err = built->program.build(std::vector<::cl::Device>{device.device}, options.c_str());
  built->build_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  built->log = built->program.getBuildInfo<CL_PROGRAM_BUILD_LOG>(device.device);
  if (err != CL_SUCCESS) {
    throw Error(ErrorKind::kOpenCl, "clBuildProgram of " + label + " failed with " +
                                        error_name(err) + " (" + std::to_string(err) +
                                        ") on device '" + device.name + "', options '" + options +
                                        "'" + all_build_logs(built->program));
  }
  spdlog::debug("built {} for '{}' in {:.1f} ms with '{}'", label, device.name, built->build_ms,
                options);
  if (!built->log.empty() && built->log.find_first_not_of(" \n\r\t") != std::string::npos) {
    spdlog::debug("build log of {} on '{}':\n{}", label, device.name, built->log);
  }
  return *programs_.emplace(key, std::move(built)).first->second;
}

Runtime::Runtime(DeviceInfo device) : device_(std::move(device)) {
  cl_int err = CL_SUCCESS;
  context_ = ::cl::Context(device_.device, nullptr, nullptr, nullptr, &err);
  check(err, "clCreateContext", device_.name);
  queue_ = ::cl::CommandQueue(context_, device_.device, 0, &err);
  check(err, "clCreateCommandQueue", device_.name);
}

::cl::Kernel Runtime::kernel(const std::string& file, const char* name) {
  cl_int err = CL_SUCCESS;
  ::cl::Kernel kernel(program(file).program, name, &err);
  check(err, (std::string("clCreateKernel(") + name + ")").c_str(), device_.name);
  return kernel;
}

}  // namespace mpuface::cl
