// mpuface: the command-line program. Errors thrown anywhere inside become one message on stderr
// and the exit status of their kind (mpuface::exit_code).
#include <cstdio>
#include <exception>

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "cli/commands.hpp"
#include "mpuface/error.hpp"

int main(int argc, char** argv) {
  using namespace mpuface;
  CLI::App app{"mpuface: 3D face recognition with MPU implicits and adaptive ICP", "mpuface"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "mpuface 0.1.0");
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
  cli::add_landmarks_command(app, global, handler);
  cli::add_identify_command(app, global, handler);
  cli::add_verify_command(app, global, handler);
  cli::add_match_command(app, global, handler);
  cli::add_bench_command(app, global, handler);
  cli::add_eval_command(app, global, handler);
  cli::add_serve_command(app, global, handler);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // CLI11 prints the message (or the help) and gives its own codes (105, 106, 109, ...); every
    // usage error exits 2, as the README promises, and --help / --version exit 0.
    return app.exit(e) == 0 ? 0 : exit_code(ErrorKind::kUsage);
  }
  spdlog::set_default_logger(spdlog::stderr_color_mt("mpuface"));
  spdlog::set_level(spdlog::level::from_str(global.log_level));
  try {
    return handler ? handler() : 0;
  } catch (const Error& e) {
    std::fprintf(stderr, "mpuface: %s: %s\n", kind_name(e.kind()), e.what());
    return exit_code(e.kind());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mpuface: internal error: %s\n", e.what());
    return exit_code(ErrorKind::kInternal);
  }
}
