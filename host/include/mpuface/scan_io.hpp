// Reading and writing scans by file extension (or by content where the extension is unknown).
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

#include "mpuface/scan.hpp"

namespace mpuface {

// kPcd: PCL's point cloud files.
enum class ScanFormat { kUnknown, kPly, kObj, kOff, kVrml, kAbs, kXyz, kPcd };

const char* format_name(ScanFormat format) noexcept;
ScanFormat format_from_extension(const std::filesystem::path& path);  // .ply .obj .off .wrl ...
ScanFormat sniff_format(std::string_view bytes);  // by magic words; kUnknown when unsure

// Parses `bytes`; `name` is used in error messages (usually the file name).
Scan parse_scan(std::string_view bytes, ScanFormat format, const std::string& name);
// Reads a file; the format comes from the extension, else from the content.
Scan read_scan(const std::filesystem::path& path);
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
