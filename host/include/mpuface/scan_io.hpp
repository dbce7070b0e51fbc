// Reading and writing scans by file extension (or by content where the extension is unknown).
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

#include "mpuface/scan.hpp"
#include "mpuface/scan_options.hpp"

namespace mpuface {

// kPcd: PCL's point cloud files; kPng: 16- or 8-bit depth images (they need intrinsics).
enum class ScanFormat { kUnknown, kPly, kObj, kOff, kVrml, kAbs, kXyz, kPcd, kPng, kBnt };

const char* format_name(ScanFormat format) noexcept;
ScanFormat format_from_extension(const std::filesystem::path& path);  // .ply .obj .off .wrl ...
ScanFormat sniff_format(std::string_view bytes);  // by magic words; kUnknown when unsure
// The points the header of a scan in `format` (kUnknown: sniffed) declares, read from the header
// alone, before anything is decoded: PLY's vertex count, PCD's POINTS, a depth PNG's width x
// height. Nullopt for formats without such a count, or a header that does not parse (the full
// parse then says what is wrong).
std::optional<std::uint64_t> declared_points(std::string_view bytes, ScanFormat format);

// Parses `bytes`; `name` is used in error messages (usually the file name). `options` map the
// parsed points and normals into millimetres and +y up (apply_read_options) and give a depth
// image its camera; without options: millimetres, +y up, and a depth image is refused.
Scan parse_scan(std::string_view bytes, ScanFormat format, const std::string& name);
Scan parse_scan(std::string_view bytes, ScanFormat format, const std::string& name,
                const ScanReadOptions& options);
// Reads a file; the format comes from the extension, else from the content.
Scan read_scan(const std::filesystem::path& path);
Scan read_scan(const std::filesystem::path& path, const ScanReadOptions& options);

// The option texts of the command line and the service, checked strictly (Error(kUsage) saying
// what is wrong): "fx,fy,cx,cy[,scale]" (fx, fy, scale positive, cx, cy non-negative, all
// finite), "mm" | "cm" | "m", "y" | "z" | "-y" | "-z" (also "+y", "+z").
CameraIntrinsics parse_intrinsics(std::string_view text);
LengthUnit parse_length_unit(std::string_view text);
UpAxis parse_up_axis(std::string_view text);
const char* length_unit_name(LengthUnit unit) noexcept;  // "mm", "cm", "m"
const char* up_axis_name(UpAxis axis) noexcept;          // "y", "z", "-y", "-z"
// Scales the points into millimetres and turns points and normals to +y up, in place.
void apply_read_options(Scan& scan, const ScanReadOptions& options);
// The bytes of a file (Error(kIo) naming it when unreadable, a directory or over 2 GiB), and the
// format read_scan would use for them.
std::string read_file_bytes(const std::filesystem::path& path);
ScanFormat detect_format(const std::filesystem::path& path, std::string_view bytes);
// Writes `bytes` to `path`, replacing it; Error(kIo) naming it when it cannot be written.
void write_file_bytes(const std::filesystem::path& path, std::string_view bytes);

struct WriteOptions {
  bool binary = true;  // PLY only: binary little-endian (true) or ascii
};
// Writable formats: PLY, VRML. Throws Error(kUsage) for others.
std::string format_scan(const Scan& scan, ScanFormat format, const WriteOptions& options = {});
void write_scan(const Scan& scan, const std::filesystem::path& path,
                const WriteOptions& options = {});

}  // namespace mpuface
