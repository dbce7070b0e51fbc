// PCD reader (PCL's Point Cloud Data file format v0.7). The header (pcd_header.cpp) names the
// fields; the points are x y z, with normal_x normal_y normal_z when present, and every other
// field (rgb, intensity, curvature, padding) is skipped by its SIZE x COUNT. Data is
//   ascii:             one point a line, the values of every field but padding;
//   binary:            packed records, row-major, little-endian, padding included;
//   binary_compressed: uint32 compressed size, uint32 uncompressed size, then LZF data that
//                      decompresses to the fields one after the other (structure of arrays:
//                      all x, then all y, ...), padding left out (or kept, by the size).
// Points with a NaN or infinite coordinate (the invalid pixels of an organised cloud) are
// dropped. A cloud with HEIGHT > 1 is a WIDTH x HEIGHT grid and is triangulated (grid_mesh.hpp)
// with the sensor at the VIEWPOINT.
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "grid_mesh.hpp"
#include "lzf.hpp"
#include "mpuface/error.hpp"
#include "pcd_header.hpp"
#include "reader_util.hpp"
#include "readers.hpp"
#include "text_cursor.hpp"

namespace mpuface::io {

namespace {

// LZF emits at most 264 bytes for 3 input bytes (a long back reference).
constexpr std::uint64_t kMaxLzfRatio = 88;

// The decoded coordinates of every point of the file; NaN marks a non-finite value.
struct PcdPoints {
  std::vector<Eigen::Vector3f> xyz;
  std::vector<Eigen::Vector3f> normal;  // empty without normal fields

  // Called once the data is known to hold `h.points` points.
  void allocate(const PcdHeader& h) {
    xyz.resize(h.points);
    if (h.normal[0] >= 0) normal.resize(h.points);
  }
};

double float_at(const char* p, std::uint32_t size) {
  unsigned char raw[8];
  std::memcpy(raw, p, size);
  if constexpr (std::endian::native == std::endian::big) {
    for (std::uint32_t i = 0; i < size / 2; ++i) std::swap(raw[i], raw[size - 1 - i]);
  }
  if (size == 4) {
    float f = 0;
    std::memcpy(&f, raw, 4);
    return f;
  }
  double d = 0;
  std::memcpy(&d, raw, 8);
  return d;
}

// Fills point `i` from `value(field)`, the value of a field (x y z and the normal: floats).
// A finite coordinate beyond float range is an error; such a normal component makes it unusable.
template <typename Value>
void decode_point(const PcdHeader& h, std::size_t i, const Value& value, PcdPoints& out,
                  const std::string& name) {
  constexpr double kMax = std::numeric_limits<float>::max();
  constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
  for (int a = 0; a < 3; ++a) {
    const double v = value(h.xyz[a]);
    if (std::isfinite(v) && std::fabs(v) > kMax) {
      throw_parse(name, "coordinate " + std::to_string(a) + " of point " + std::to_string(i) +
                            " is out of float range");
    }
    out.xyz[i][a] = std::isfinite(v) ? static_cast<float>(v) : kNaN;
    if (out.normal.empty()) continue;
    const double n = value(h.normal[a]);
    out.normal[i][a] = std::isfinite(n) && std::fabs(n) <= kMax ? static_cast<float>(n) : kNaN;
  }
}

const PcdField& field_of(const PcdHeader& h, int f) {
  return h.fields[static_cast<std::size_t>(f)];
}

void read_binary(std::string_view bytes, const PcdHeader& h, const std::string& name,
                 PcdPoints& out) {
  const std::uint64_t need = h.points * h.record_bytes;
  const std::size_t left = bytes.size() - h.data_offset;
  if (h.record_bytes != 0 && h.points > left / h.record_bytes) {
    throw_parse_at_byte(name, h.data_offset,
                        "truncated: binary data of " + std::to_string(h.points) + " points x " +
                            std::to_string(h.record_bytes) + " bytes needs " +
                            std::to_string(need) + " bytes, only " + std::to_string(left) +
                            " left");
  }
  out.allocate(h);
  const char* base = bytes.data() + h.data_offset;
  for (std::size_t i = 0; i < h.points; ++i) {
    const char* record = base + i * h.record_bytes;
    decode_point(
        h, i, [&](int f) { return float_at(record + field_of(h, f).offset, field_of(h, f).size); },
        out, name);
  }
}

std::uint32_t read_u32(std::string_view bytes, std::size_t at) {
  const auto b = [&](std::size_t k) {
    return static_cast<std::uint32_t>(static_cast<unsigned char>(bytes[at + k]));
  };
  return b(0) | (b(1) << 8) | (b(2) << 16) | (b(3) << 24);
}

void read_compressed(std::string_view bytes, const PcdHeader& h, const std::string& name,
                     PcdPoints& out) {
  const std::size_t at = h.data_offset;
  if (bytes.size() - at < 8) {
    throw_parse_at_byte(name, at, "truncated: binary_compressed data lacks its two sizes");
  }
  const std::uint64_t compressed = read_u32(bytes, at);
  const std::uint64_t uncompressed = read_u32(bytes, at + 4);
  if (compressed > bytes.size() - at - 8) {
    throw_parse_at_byte(name, at,
                        "compressed size " + std::to_string(compressed) + " is more than the " +
                            std::to_string(bytes.size() - at - 8) + " bytes that follow");
  }
  std::uint64_t packed = 0;  // the fields without padding
  for (const PcdField& f : h.fields) packed += f.padding() ? 0 : f.bytes();
  // PCL leaves padding out; a writer that keeps it gives the full record's size.
  const bool padded =
      uncompressed != h.points * packed && uncompressed == h.points * h.record_bytes;
  if (!padded && uncompressed != h.points * packed) {
    throw_parse_at_byte(name, at + 4,
                        "uncompressed size " + std::to_string(uncompressed) + " is not POINTS " +
                            std::to_string(h.points) + " x " + std::to_string(packed) +
                            " bytes of fields");
  }
  if (uncompressed > compressed * kMaxLzfRatio) {
    throw_parse_at_byte(name, at,
                        "uncompressed size " + std::to_string(uncompressed) + " cannot come from " +
                            std::to_string(compressed) + " bytes of LZF data");
  }
  out.allocate(h);
  const std::string soa = lzf_decompress(bytes.substr(at + 8, compressed),
                                         static_cast<std::size_t>(uncompressed), name, at + 8);
  std::vector<std::size_t> start(h.fields.size(), 0);
  std::size_t offset = 0;
  for (std::size_t f = 0; f < h.fields.size(); ++f) {
    start[f] = offset;
    if (padded || !h.fields[f].padding()) offset += h.points * h.fields[f].bytes();
  }
  for (std::size_t i = 0; i < h.points; ++i) {
    decode_point(
        h, i,
        [&](int f) {
          const PcdField& field = field_of(h, f);
          return float_at(soa.data() + start[static_cast<std::size_t>(f)] + i * field.bytes(),
                          field.size);
        },
        out, name);
  }
}

void read_ascii(TextCursor& cursor, const PcdHeader& h, const std::string& name, PcdPoints& out) {
  cursor.require_text();
  // The token of each field's first value; padding has none.
  std::vector<std::size_t> token(h.fields.size(), 0);
  std::size_t tokens = 0;
  for (std::size_t f = 0; f < h.fields.size(); ++f) {
    token[f] = tokens;
    if (!h.fields[f].padding()) tokens += h.fields[f].count;
  }
  require_claim(h.points, 2 * tokens, cursor.remaining() + 1, "points", cursor);
  out.allocate(h);
  LineReader lines(cursor);
  std::vector<std::string_view> values;
  for (std::size_t i = 0; i < h.points; ++i) {
    if (!lines.next(values)) {
      cursor.fail("unexpected end of file after " + std::to_string(i) + " of POINTS " +
                  std::to_string(h.points) + " points");
    }
    if (values.size() != tokens) {
      lines.fail("point " + std::to_string(i) + " has " + std::to_string(values.size()) +
                 " values, the fields have " + std::to_string(tokens));
    }
    decode_point(
        h, i,
        [&](int f) {
          const std::string_view text = values[token[static_cast<std::size_t>(f)]];
          double v = 0;
          if (!parse_double(text, v)) {
            lines.fail("field " + quoted(field_of(h, f).name) + " of point " + std::to_string(i) +
                       " is not a number: " + quoted(text));
          }
          return v;
        },
        out, name);
  }
  if (lines.next(values))
    lines.fail("more data after the POINTS " + std::to_string(h.points) + " points");
}

// The valid points (every coordinate finite) in file order, their grid triangles when the cloud
// is organised, their normals when every one is usable.
Scan build_scan(const PcdHeader& h, const PcdPoints& in, const std::string& name) {
  Scan scan;
  std::vector<std::uint32_t> index(in.xyz.size(), kNoPoint);
  bool normals = !in.normal.empty();
  for (std::size_t i = 0; i < in.xyz.size(); ++i) {
    if (!in.xyz[i].allFinite()) continue;
    index[i] = static_cast<std::uint32_t>(scan.points.size());
    scan.points.push_back(in.xyz[i]);
    if (normals) {
      normals = in.normal[i].allFinite();
      scan.normals.push_back(in.normal[i]);
    }
  }
  if (scan.points.empty()) {
    throw_parse(name, "no valid points: all " + std::to_string(in.xyz.size()) +
                          " have a NaN or infinite coordinate");
  }
  if (!normals || !make_unit(scan.normals)) scan.normals.clear();
  if (h.height > 1) {
    scan.triangles = triangulate_grid(index, h.height, h.width, scan.points, h.viewpoint);
  }
  return scan;
}

}  // namespace

Scan read_pcd(std::string_view bytes, const std::string& name) {
  TextCursor cursor(bytes, name);
  const PcdHeader header = read_pcd_header(cursor);
  TextCursor(bytes.substr(0, header.data_offset), name).require_text();
  PcdPoints points;
  switch (header.data) {
    case PcdData::kAscii:
      read_ascii(cursor, header, name, points);
      break;
    case PcdData::kBinary:
      read_binary(bytes, header, name, points);
      break;
    case PcdData::kBinaryCompressed:
      read_compressed(bytes, header, name, points);
      break;
  }
  Scan scan = build_scan(header, points, name);
  validate_scan(scan, name);
  return scan;
}

}  // namespace mpuface::io
