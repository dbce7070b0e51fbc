// mpuface: the command-line program. Errors thrown anywhere inside become one message on stderr
// (with --json: {"error": {"code", "message", "exit_status"}} on stdout, the codes of the
// service's errors) and the exit status of their kind (mpuface::exit_code).
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>

#include <nlohmann/json.hpp>

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "api/status.hpp"
#include "cli/commands.hpp"
#include "mpuface/engine.hpp"
#include "mpuface/error.hpp"

namespace {

// Every command's --json: an error is a JSON document on stdout too, so that a script reading
// stdout always gets JSON. The code is the service's for the same error (api::status_code_key).
bool wants_json(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--json") == 0) return true;
  }
  return false;
}

int report(bool json, mpuface::StatusCode code, const char* kind, const std::string& message,
           int exit_status) {
  std::fprintf(stderr, "mpuface: %s: %s\n", kind, message.c_str());
  if (json) {
    const nlohmann::json out = {{"error",
                                 {{"code", mpuface::api::status_code_key(code)},
                                  {"message", message},
                                  {"exit_status", exit_status}}}};
    std::printf("%s\n", out.dump(2, ' ', false, nlohmann::json::error_handler_t::replace).c_str());
  }
  return exit_status;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace mpuface;
  const bool json = wants_json(argc, argv);
  CLI::App app{"mpuface: 3D face recognition with MPU implicits and adaptive ICP", "mpuface"};
  app.require_subcommand(1);
  app.set_version_flag("--version", version_string());
  cli::GlobalOptions global;
  app.add_option("--device", global.device,
                 "OpenCL device: an index or a name substring (default: MPUFACE_OPENCL_DEVICE, "
                 "else the first GPU, else PoCL's CPU device)");
  app.add_option("--log-level", global.log_level, "trace, debug, info, warn, error or off")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "off"}));

  cli::Handler handler;
  cli::add_devices_command(app, global, handler);
  cli::add_info_command(app, global, handler);
  cli::add_convert_command(app, global, handler);
  cli::add_synth_command(app, global, handler);
  cli::add_render_command(app, global, handler);
  cli::add_demo_command(app, global, handler);
  cli::add_enroll_command(app, global, handler);
  cli::add_gallery_command(app, global, handler);
  cli::add_gallery_cohort_command(&app, "calibrate", global, handler);
  cli::add_landmarks_command(app, global, handler);
  cli::add_identify_command(app, global, handler);
  cli::add_search_command(app, global, handler);
  cli::add_verify_command(app, global, handler);
  cli::add_match_command(app, global, handler);
  cli::add_bench_command(app, global, handler);
  cli::add_eval_command(app, global, handler);
  cli::add_serve_command(app, global, handler);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // CLI11 gives its own codes (105, 106, 109, ...); every usage error exits 2, as the README
    // promises, and --help / --version exit 0.
    if (e.get_exit_code() == 0) return app.exit(e);
    if (json) {
      return report(true, StatusCode::kInvalidArgument, "usage error", e.what(),
                    exit_code(ErrorKind::kUsage));
    }
    app.exit(e);
    return exit_code(ErrorKind::kUsage);
  }
  spdlog::set_default_logger(spdlog::stderr_color_mt("mpuface"));
  spdlog::set_level(spdlog::level::from_str(global.log_level));
  try {
    return handler ? handler() : 0;
  } catch (const Error& e) {
    const Status st = api::status_of(std::current_exception());
    return report(json, st.code, kind_name(e.kind()), e.what(), exit_code(e.kind()));
  } catch (const std::exception& e) {
    return report(json, StatusCode::kInternal, "internal error", e.what(),
                  exit_code(ErrorKind::kInternal));
  }
}
