// mpuface devices [--json]: every OpenCL device, with a self-test against a CPU reference.
#include <cstdio>

#include <nlohmann/json.hpp>

#include "cl/devices.hpp"
#include "cl/selftest.hpp"
#include "cli/commands.hpp"

namespace mpuface::cli {

namespace {

struct DevicesOptions {
  bool json = false;
};

int run_devices(const DevicesOptions& o, const GlobalOptions& global) {
  const auto devices = cl::list_devices();
  const int chosen = cl::select_device(devices, global.device).index;
  nlohmann::json out = {{"devices", nlohmann::json::array()}};
  bool all_pass = true;
  for (const cl::DeviceInfo& d : devices) {
    const cl::SelfTestResult r = cl::run_selftest(d);
    all_pass = all_pass && r.pass;
    if (o.json) {
      out["devices"].push_back({{"index", d.index},
                                {"platform", d.platform},
                                {"name", d.name},
                                {"type", cl::type_name(d.type)},
                                {"selftest", r.pass ? "pass" : "fail"},
                                {"ms", r.ms},
                                {"build_ms", r.build_ms},
                                {"selected", d.index == chosen},
                                {"version", d.version},
                                {"compute_units", d.compute_units},
                                {"global_mem_bytes", d.global_mem_bytes},
                                {"detail", r.detail}});
      continue;
    }
    std::printf("%c [%d] %s / %s (%s, %s, %u compute units, %.0f MiB)\n",
                d.index == chosen ? '*' : ' ', d.index, d.platform.c_str(), d.name.c_str(),
                cl::type_name(d.type), d.version.c_str(), d.compute_units,
                static_cast<double>(d.global_mem_bytes) / (1 << 20));
    std::printf("      self-test %s in %.2f ms (build %.0f ms): %s\n", r.pass ? "PASS" : "FAIL",
                r.ms, r.build_ms, r.detail.c_str());
  }
  if (o.json) {
    std::printf("%s\n", out.dump(2).c_str());
  } else {
    std::printf("* = the device mpuface uses (--device or MPUFACE_OPENCL_DEVICE to change)\n");
  }
  return all_pass ? 0 : 1;
}

}  // namespace

void add_devices_command(CLI::App& app, const GlobalOptions& global, Handler& handler) {
  auto* cmd = app.add_subcommand("devices", "List OpenCL devices and self-test each one");
  auto o = std::make_shared<DevicesOptions>();
  cmd->add_flag("--json", o->json, "Machine-readable output");
  cmd->callback(
      [&global, &handler, o] { handler = [&global, o] { return run_devices(*o, global); }; });
}

}  // namespace mpuface::cli
