// One parser per format, all over an in-memory byte buffer so that they can be fuzzed directly.
// `name` appears in every error message. Each returns a scan that passed validate_scan().
#pragma once

#include <string>
#include <string_view>

#include "mpuface/scan.hpp"

namespace mpuface::io {

Scan read_ply(std::string_view bytes, const std::string& name);
Scan read_obj(std::string_view bytes, const std::string& name);
Scan read_off(std::string_view bytes, const std::string& name);
Scan read_vrml(std::string_view bytes, const std::string& name);
Scan read_abs(std::string_view bytes, const std::string& name);
Scan read_xyz(std::string_view bytes, const std::string& name);
Scan read_pcd(std::string_view bytes, const std::string& name);

std::string write_ply(const Scan& scan, bool binary);
std::string write_vrml(const Scan& scan);

}  // namespace mpuface::io
