// The scan-reading options every command that reads a scan offers, added by one helper so that
// they read the same everywhere: --intrinsics (depth images), --units and --up-axis
// (mpuface/scan_options.hpp, docs/formats.md).
#pragma once

#include <string>

#include <CLI/CLI.hpp>

#include "mpuface/scan_options.hpp"

namespace mpuface::cli {

struct ScanOptionsCli {
  std::string intrinsics;  // "fx,fy,cx,cy[,scale]", empty = none
  std::string units = "mm";
  std::string up_axis = "y";
};

// --intrinsics, --units and --up-axis on `cmd`, each checked while parsing (a usage error that
// says what is wrong).
void add_scan_read_options(CLI::App* cmd, ScanOptionsCli& o);
ScanReadOptions scan_read_options(const ScanOptionsCli& o);

}  // namespace mpuface::cli
