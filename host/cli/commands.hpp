// Each subcommand of `mpuface` registers itself on the app; main() runs the one chosen.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace mpuface::cli {

struct GlobalOptions {
  std::string device;  // --device, else MPUFACE_OPENCL_DEVICE
  std::string log_level = "warn";
};

// The handler to run once parsing succeeded; set by whichever subcommand was given.
using Handler = std::function<int()>;

void add_devices_command(CLI::App& app, const GlobalOptions& global, Handler& handler);
void add_info_command(CLI::App& app, const GlobalOptions& global, Handler& handler);
void add_convert_command(CLI::App& app, const GlobalOptions& global, Handler& handler);
void add_synth_command(CLI::App& app, const GlobalOptions& global, Handler& handler);
void add_render_command(CLI::App& app, const GlobalOptions& global, Handler& handler);
void add_demo_command(CLI::App& app, const GlobalOptions& global, Handler& handler);
void add_enroll_command(CLI::App& app, const GlobalOptions& global, Handler& handler);
void add_gallery_command(CLI::App& app, const GlobalOptions& global, Handler& handler);
// `gallery cohort`, a subcommand of `gallery` (cmd_gallery_cohort.cpp).
// Registered twice: `gallery cohort` and the top-level `calibrate`.
// gallery shard / gallery merge (cmd_gallery_shard.cpp), under the gallery command.
void add_gallery_shard_commands(CLI::App* gallery, Handler& handler);
void add_gallery_cohort_command(CLI::App* parent, const std::string& name,
                                const GlobalOptions& global, Handler& handler);
void add_landmarks_command(CLI::App& app, const GlobalOptions& global, Handler& handler);
void add_identify_command(CLI::App& app, const GlobalOptions& global, Handler& handler);
void add_search_command(CLI::App& app, const GlobalOptions& global, Handler& handler);
void add_verify_command(CLI::App& app, const GlobalOptions& global, Handler& handler);
void add_match_command(CLI::App& app, const GlobalOptions& global, Handler& handler);
void add_bench_command(CLI::App& app, const GlobalOptions& global, Handler& handler);
void add_eval_command(CLI::App& app, const GlobalOptions& global, Handler& handler);
void add_serve_command(CLI::App& app, const GlobalOptions& global, Handler& handler);

// "a, b,c" -> {"a", "b", "c"} (blanks trimmed, empty items dropped).
std::vector<std::string> split_list(const std::string& text);

}  // namespace mpuface::cli
