#include "cli/scan_options_cli.hpp"

#include <functional>

#include "mpuface/error.hpp"
#include "mpuface/scan_io.hpp"

namespace mpuface::cli {

namespace {

// A CLI11 check that runs the strict parser and reports its message.
CLI::Validator strict(const std::function<void(const std::string&)>& parse, const char* name) {
  return CLI::Validator(
      [parse](std::string& text) -> std::string {
        try {
          parse(text);
          return {};
        } catch (const Error& e) {
          return e.what();
        }
      },
      "", name);
}

}  // namespace

void add_scan_read_options(CLI::App* cmd, ScanOptionsCli& o) {
  cmd->add_option("--intrinsics", o.intrinsics,
                  "Camera of a depth image (.png): focal lengths and principal point in pixels, "
                  "SCALE the length of one depth unit in --units (default 1: millimetres)")
      ->type_name("FX,FY,CX,CY[,SCALE]")
      ->check(strict([](const std::string& t) { parse_intrinsics(t); }, "INTRINSICS"));
  cmd->add_option("--units", o.units, "Unit of the file's lengths: mm, cm or m")
      ->type_name("mm|cm|m")
      ->check(strict([](const std::string& t) { parse_length_unit(t); }, "UNITS"))
      ->capture_default_str();
  cmd->add_option("--up-axis", o.up_axis,
                  "The file's up axis: y (mpuface's own), z (Z up, face along -y: Blender, 3ds "
                  "Max), -y (Y down, face along -z: a camera's optical frame, e.g. PCL), -z "
                  "(Z down, face along +y)")
      ->type_name("y|z|-y|-z")
      ->check(strict([](const std::string& t) { parse_up_axis(t); }, "UP_AXIS"))
      ->capture_default_str();
}

ScanReadOptions scan_read_options(const ScanOptionsCli& o) {
  ScanReadOptions options;
  if (!o.intrinsics.empty()) options.intrinsics = parse_intrinsics(o.intrinsics);
  options.units = parse_length_unit(o.units);
  options.up_axis = parse_up_axis(o.up_axis);
  return options;
}

}  // namespace mpuface::cli
