// One parser per format, all over an in-memory byte buffer so that they can be fuzzed directly.
// `name` appears in every error message. Each returns a scan that passed validate_scan().
#pragma once

#include <string>
#include <string_view>

#include "mpuface/scan.hpp"
#include "mpuface/scan_options.hpp"

namespace mpuface::io {

Scan read_ply(std::string_view bytes, const std::string& name);
Scan read_obj(std::string_view bytes, const std::string& name);
Scan read_off(std::string_view bytes, const std::string& name);
Scan read_vrml(std::string_view bytes, const std::string& name);
Scan read_abs(std::string_view bytes, const std::string& name);
Scan read_bnt(std::string_view bytes, const std::string& name);  // Bosphorus
Scan read_xyz(std::string_view bytes, const std::string& name);
Scan read_pcd(std::string_view bytes, const std::string& name);
// A greyscale 8- or 16-bit PNG of depth values (0 = no depth), back-projected through
// `intrinsics` (CameraIntrinsics in mpuface/scan_options.hpp) and triangulated; without
// intrinsics, Error(kUsage) naming `name` and the --intrinsics option.
Scan read_depth_png(std::string_view bytes, const std::string& name,
                    const std::optional<CameraIntrinsics>& intrinsics);

std::string write_ply(const Scan& scan, bool binary);
std::string write_vrml(const Scan& scan);

}  // namespace mpuface::io
