// Writers for the PCD tests: a PCD file (v0.7) of given fields and points in any of the three
// encodings, and an LZF encoder (the liblzf format the reader decodes: literal runs and back
// references, found by a greedy search, so repeated bytes give overlapping copies).
#pragma once

#include <cstdint>
#include <cstring>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "test_util.hpp"

namespace mpuface::testing {

// Literal runs only (valid LZF: control byte n - 1, then n <= 32 bytes).
inline std::string lzf_literals(std::string_view in) {
  std::string out;
  for (std::size_t i = 0; i < in.size(); i += 32) {
    const std::size_t n = std::min<std::size_t>(32, in.size() - i);
    out.push_back(static_cast<char>(n - 1));
    out.append(in.substr(i, n));
  }
  return out;
}

// Greedy LZF: at each byte the longest earlier match (3..264 bytes, at most 8192 back).
inline std::string lzf_compress(std::string_view in) {
  std::string out, literal;
  const auto flush = [&] {
    out += lzf_literals(literal);
    literal.clear();
  };
  std::size_t i = 0;
  while (i < in.size()) {
    std::size_t best = 0, distance = 0;
    for (std::size_t d = 1; d <= std::min<std::size_t>(i, 8192); ++d) {
      std::size_t n = 0;
      while (i + n < in.size() && n < 264 && in[i + n] == in[i + n - d]) ++n;
      if (n > best) best = n, distance = d;
    }
    if (best < 3) {
      literal.push_back(in[i++]);
      continue;
    }
    flush();
    const std::size_t length = best - 2, offset = distance - 1;
    out.push_back(static_cast<char>((std::min<std::size_t>(length, 7) << 5) | (offset >> 8)));
    if (length >= 7) out.push_back(static_cast<char>(length - 7));
    out.push_back(static_cast<char>(offset & 255));
    i += best;
  }
  flush();
  return out;
}

struct PcdFieldSpec {
  std::string name;
  char type = 'F';
  int size = 4;
  int count = 1;
};

struct PcdCloud {
  std::vector<PcdFieldSpec> fields;
  std::size_t width = 0, height = 1;
  std::vector<Eigen::Vector3f> points;   // NaN allowed: an invalid point
  std::vector<Eigen::Vector3f> normals;  // used by normal_x normal_y normal_z
  std::string viewpoint = "0 0 0 1 0 0 0";
};

inline std::string pcd_header(const PcdCloud& c, const std::string& data) {
  std::string fields, sizes, types, counts;
  for (const PcdFieldSpec& f : c.fields) {
    fields += " " + f.name;
    sizes += " " + std::to_string(f.size);
    types += std::string(" ") + f.type;
    counts += " " + std::to_string(f.count);
  }
  return "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS" + fields + "\nSIZE" +
         sizes + "\nTYPE" + types + "\nCOUNT" + counts + "\nWIDTH " + std::to_string(c.width) +
         "\nHEIGHT " + std::to_string(c.height) + "\nVIEWPOINT " + c.viewpoint + "\nPOINTS " +
         std::to_string(c.width * c.height) + "\nDATA " + data + "\n";
}

// The value a field holds for point i: a coordinate, or a filler for the other fields.
inline std::optional<float> pcd_value(const PcdCloud& c, const std::string& name, std::size_t i) {
  static const char* kNames[6] = {"x", "y", "z", "normal_x", "normal_y", "normal_z"};
  for (int s = 0; s < 6; ++s) {
    if (name == kNames[s]) return s < 3 ? c.points[i][s] : c.normals[i][s - 3];
  }
  return std::nullopt;
}

// The bytes of one field of point i (little-endian, as on every machine the tests run on).
inline std::string pcd_field_bytes(const PcdCloud& c, const PcdFieldSpec& f, std::size_t i) {
  std::string out;
  const std::optional<float> v = pcd_value(c, f.name, i);
  for (int k = 0; k < f.count; ++k) {
    char raw[8] = {};
    if (v && f.size == 4) std::memcpy(raw, &*v, 4);
    if (v && f.size == 8) {
      const double d = *v;
      std::memcpy(raw, &d, 8);
    }
    if (!v) std::memset(raw, f.name == "_" ? 0 : 0x5a + k, sizeof raw);
    out.append(raw, static_cast<std::size_t>(f.size));
  }
  return out;
}

inline std::string write_pcd_ascii(const PcdCloud& c) {
  std::string out = pcd_header(c, "ascii");
  for (std::size_t i = 0; i < c.points.size(); ++i) {
    std::string line;
    for (const PcdFieldSpec& f : c.fields) {
      if (f.name == "_") continue;
      const std::optional<float> v = pcd_value(c, f.name, i);
      for (int k = 0; k < f.count; ++k) {
        line += (line.empty() ? "" : " ") + (v ? shortest(*v) : std::to_string(7 + k));
      }
    }
    out += line + "\n";
  }
  return out;
}

inline std::string write_pcd_binary(const PcdCloud& c) {
  std::string out = pcd_header(c, "binary");
  for (std::size_t i = 0; i < c.points.size(); ++i) {
    for (const PcdFieldSpec& f : c.fields) out += pcd_field_bytes(c, f, i);
  }
  return out;
}

// The uncompressed structure of arrays: each field's values for every point, padding left out.
inline std::string pcd_soa(const PcdCloud& c) {
  std::string soa;
  for (const PcdFieldSpec& f : c.fields) {
    if (f.name == "_") continue;
    for (std::size_t i = 0; i < c.points.size(); ++i) soa += pcd_field_bytes(c, f, i);
  }
  return soa;
}

inline std::string u32_bytes(std::uint32_t v) {
  std::string out;
  for (int k = 0; k < 4; ++k) out.push_back(static_cast<char>((v >> (8 * k)) & 255));
  return out;
}

// binary_compressed with `lzf` as the compressed stream of pcd_soa(c).
inline std::string write_pcd_compressed(const PcdCloud& c, const std::string& lzf,
                                        std::size_t uncompressed) {
  return pcd_header(c, "binary_compressed") + u32_bytes(static_cast<std::uint32_t>(lzf.size())) +
         u32_bytes(static_cast<std::uint32_t>(uncompressed)) + lzf;
}

}  // namespace mpuface::testing
