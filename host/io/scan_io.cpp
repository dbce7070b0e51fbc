#include "mpuface/scan_io.hpp"

#include <algorithm>
#include <cctype>
#include <fstream>
#include <system_error>

#include "mpuface/error.hpp"
#include "readers.hpp"

namespace mpuface {

namespace {

// Scans larger than this are refused before reading: no face scan is near it.
constexpr std::uintmax_t kMaxScanBytes = 2ull << 30;

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

}  // namespace

std::string read_file_bytes(const std::filesystem::path& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw Error(ErrorKind::kIo, path.string() + ": is a directory, not a scan file");
  }
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (ec) throw Error(ErrorKind::kIo, path.string() + ": cannot read: " + ec.message());
  if (size > kMaxScanBytes) {
    throw Error(ErrorKind::kIo, path.string() + ": " + std::to_string(size) +
                                    " bytes is larger than the 2 GiB limit for a scan");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(ErrorKind::kIo, path.string() + ": cannot open for reading");
  std::string bytes(static_cast<std::size_t>(size), '\0');
  in.read(bytes.data(), static_cast<std::streamsize>(size));
  if (static_cast<std::uintmax_t>(in.gcount()) != size) {
    throw Error(ErrorKind::kIo, path.string() + ": short read");
  }
  return bytes;
}

const char* format_name(ScanFormat format) noexcept {
  switch (format) {
    case ScanFormat::kPly:
      return "PLY";
    case ScanFormat::kObj:
      return "OBJ";
    case ScanFormat::kOff:
      return "OFF";
    case ScanFormat::kVrml:
      return "VRML";
    case ScanFormat::kAbs:
      return "ABS";
    case ScanFormat::kXyz:
      return "XYZ";
    case ScanFormat::kPcd:
      return "PCD";
    case ScanFormat::kPng:
      return "PNG";
    case ScanFormat::kBnt:
      return "BNT";
    case ScanFormat::kUnknown:
      break;
  }
  return "unknown";
}

ScanFormat format_from_extension(const std::filesystem::path& path) {
  const std::string ext = lower(path.extension().string());
  if (ext == ".ply") return ScanFormat::kPly;
  if (ext == ".obj") return ScanFormat::kObj;
  if (ext == ".off") return ScanFormat::kOff;
  if (ext == ".wrl" || ext == ".vrml") return ScanFormat::kVrml;
  if (ext == ".abs") return ScanFormat::kAbs;
  if (ext == ".xyz" || ext == ".txt" || ext == ".pts") return ScanFormat::kXyz;
  if (ext == ".pcd") return ScanFormat::kPcd;
  if (ext == ".png") return ScanFormat::kPng;
  if (ext == ".bnt") return ScanFormat::kBnt;
  return ScanFormat::kUnknown;
}

ScanFormat sniff_format(std::string_view bytes) {
  const auto starts = [&](std::string_view magic) {
    return bytes.substr(0, magic.size()) == magic;
  };
  if (starts("ply\n") || starts("ply\r\n")) return ScanFormat::kPly;
  if (starts("#VRML")) return ScanFormat::kVrml;
  if (starts("OFF") || starts("NOFF") || starts("COFF")) return ScanFormat::kOff;
  if (starts("\x89PNG\r\n\x1a\n")) return ScanFormat::kPng;
  // PCD: PCL writes the comment line "# .PCD v0.7 - Point Cloud Data file format" first.
  if (starts("# .PCD") || starts("VERSION") || starts("FIELDS")) return ScanFormat::kPcd;
  const std::string_view head = bytes.substr(0, 256);
  if (head.find(" rows") != std::string_view::npos &&
      head.find(" columns") != std::string_view::npos) {
    return ScanFormat::kAbs;
  }
  // OBJ: a line that starts with "v " (possibly after comments).
  if (starts("v ") || head.find("\nv ") != std::string_view::npos) return ScanFormat::kObj;
  return ScanFormat::kUnknown;
}

namespace {

Scan parse_format(std::string_view bytes, ScanFormat format, const std::string& name,
                  const ScanReadOptions& options) {
  if (bytes.empty()) throw_parse(name, "empty file");
  switch (format) {
    case ScanFormat::kPly:
      return io::read_ply(bytes, name);
    case ScanFormat::kObj:
      return io::read_obj(bytes, name);
    case ScanFormat::kOff:
      return io::read_off(bytes, name);
    case ScanFormat::kVrml:
      return io::read_vrml(bytes, name);
    case ScanFormat::kAbs:
      return io::read_abs(bytes, name);
    case ScanFormat::kXyz:
      return io::read_xyz(bytes, name);
    case ScanFormat::kPcd:
      return io::read_pcd(bytes, name);
    case ScanFormat::kPng:
      return io::read_depth_png(bytes, name, options.intrinsics);
    case ScanFormat::kBnt:
      return io::read_bnt(bytes, name);
    case ScanFormat::kUnknown:
      break;
  }
  throw_parse(name,
              "unknown scan format (expected .ply, .obj, .off, .wrl, .abs, .bnt, .xyz, .pcd or a "
              "depth .png, or a file starting with a PLY/OFF/VRML/PCD/PNG header)");
}

}  // namespace

Scan parse_scan(std::string_view bytes, ScanFormat format, const std::string& name) {
  return parse_scan(bytes, format, name, ScanReadOptions{});
}

Scan parse_scan(std::string_view bytes, ScanFormat format, const std::string& name,
                const ScanReadOptions& options) {
  Scan scan = parse_format(bytes, format, name, options);
  if (options.units != LengthUnit::kMillimetre || options.up_axis != UpAxis::kY) {
    apply_read_options(scan, options);
    validate_scan(scan, name);  // a coordinate in metres may overflow float as millimetres
  }
  return scan;
}

ScanFormat detect_format(const std::filesystem::path& path, std::string_view bytes) {
  const ScanFormat format = format_from_extension(path);
  return format == ScanFormat::kUnknown ? sniff_format(bytes) : format;
}

Scan read_scan(const std::filesystem::path& path) {
  return read_scan(path, ScanReadOptions{});
}

Scan read_scan(const std::filesystem::path& path, const ScanReadOptions& options) {
  const std::string bytes = read_file_bytes(path);
  return parse_scan(bytes, detect_format(path, bytes), path.string(), options);
}

std::string format_scan(const Scan& scan, ScanFormat format, const WriteOptions& options) {
  validate_scan(scan, "scan to write");
  switch (format) {
    case ScanFormat::kPly:
      return io::write_ply(scan, options.binary);
    case ScanFormat::kVrml:
      return io::write_vrml(scan);
    default:
      break;
  }
  throw Error(ErrorKind::kUsage, std::string("cannot write ") + format_name(format) +
                                     " files; writable formats are .ply and .wrl");
}

void write_scan(const Scan& scan, const std::filesystem::path& path, const WriteOptions& options) {
  const ScanFormat format = format_from_extension(path);
  write_file_bytes(path, format_scan(scan, format, options));
}

void write_file_bytes(const std::filesystem::path& path, std::string_view bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw Error(ErrorKind::kIo, path.string() + ": cannot open for writing");
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  out.close();
  if (!out) throw Error(ErrorKind::kIo, path.string() + ": write failed (disk full?)");
}

}  // namespace mpuface
