// The points a scan's header declares, from the header alone (scan_io.hpp): what a service
// checks against its limit before it decodes or allocates anything.
#include <cstring>

#include "io/pcd_header.hpp"
#include "io/ply_header.hpp"
#include "io/text_cursor.hpp"
#include "mpuface/error.hpp"
#include "mpuface/scan_io.hpp"

namespace mpuface {

namespace {

// A PNG's IHDR: the signature, the chunk's length and type, then width and height (big-endian).
std::optional<std::uint64_t> png_pixels(std::string_view bytes) {
  static const unsigned char kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (bytes.size() < 24 || std::memcmp(bytes.data(), kSignature, 8) != 0 ||
      bytes.substr(12, 4) != "IHDR") {
    return std::nullopt;
  }
  const auto be32 = [&](std::size_t at) {
    std::uint64_t v = 0;
    for (std::size_t i = 0; i < 4; ++i) v = (v << 8) | static_cast<unsigned char>(bytes[at + i]);
    return v;
  };
  return be32(16) * be32(20);
}

}  // namespace

std::optional<std::uint64_t> declared_points(std::string_view bytes, ScanFormat format) {
  if (format == ScanFormat::kUnknown) format = sniff_format(bytes);
  try {
    switch (format) {
      case ScanFormat::kPly: {
        io::TextCursor cursor(bytes, "header", '\0');
        const io::PlyHeader header = io::parse_ply_header(bytes, cursor);
        const io::PlyElement* vertex = header.find("vertex");
        return vertex ? std::optional<std::uint64_t>(vertex->count) : std::nullopt;
      }
      case ScanFormat::kPcd: {
        io::TextCursor cursor(bytes, "header");
        return io::read_pcd_header(cursor).points;
      }
      case ScanFormat::kPng:
        return png_pixels(bytes);
      default:
        return std::nullopt;
    }
  } catch (const Error&) {
    return std::nullopt;  // the full parse names what is wrong
  }
}

}  // namespace mpuface
