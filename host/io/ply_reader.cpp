// PLY reader: the header (ply_header.cpp) describes the elements; the body is read through one of
// two sources with the same interface, so the element readers below serve ascii and binary.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <optional>

#include "mpuface/error.hpp"
#include "ply_header.hpp"
#include "ply_source.hpp"
#include "readers.hpp"

namespace mpuface::io {

namespace {

// An integral value read as double, printed without a cast that could overflow.
std::string integer_text(double value) {
  char buffer[64];
  const auto r = std::to_chars(buffer, buffer + sizeof buffer, value, std::chars_format::fixed, 0);
  return r.ec == std::errc() ? std::string(buffer, r.ptr) : std::string("?");
}

template <typename Source>
std::uint64_t list_count(Source& source, const PlyProperty& property) {
  const double count = source.value(property.count_type, property);
  if (count < 0) {
    source.fail("negative list count " + integer_text(count) + " for " + ply_quoted(property.name));
  }
  source.need_items(static_cast<std::uint64_t>(count), property.type);
  return static_cast<std::uint64_t>(count);
}

template <typename Source>
void skip_property(Source& source, const PlyProperty& property) {
  if (!property.is_list) return source.skip_value(property.type, property);
  const std::uint64_t count = list_count(source, property);
  for (std::uint64_t i = 0; i < count; ++i) source.skip_value(property.type, property);
}

// What each vertex property feeds: 0-2 point, 3-5 normal, 6-8 colour, -1 skipped.
struct VertexLayout {
  std::vector<int> slots;
  bool normals = false;
  bool colors = false;
};

VertexLayout vertex_layout(const PlyElement& vertex, const std::string& name) {
  static constexpr const char* kNames[9] = {"x",  "y",   "z",     "nx",  "ny",
                                            "nz", "red", "green", "blue"};
  VertexLayout layout;
  bool found[9] = {};
  for (const PlyProperty& p : vertex.properties) {
    int slot = -1;
    for (int s = 0; s < 9; ++s) {
      if (p.name == kNames[s]) slot = s;
    }
    if (slot >= 0 && p.is_list) {
      throw_parse_at_line(name, vertex.line,
                          "vertex property " + ply_quoted(p.name) + " is a list");
    }
    if (slot >= 0) found[slot] = true;
    layout.slots.push_back(slot);
  }
  for (int s = 0; s < 3; ++s) {
    if (!found[s]) {
      throw_parse_at_line(name, vertex.line,
                          std::string("vertex element lacks property '") + kNames[s] + "'");
    }
  }
  layout.normals = found[3] || found[4] || found[5];
  layout.colors = found[6] || found[7] || found[8];
  if (layout.normals && !(found[3] && found[4] && found[5])) {
    throw_parse_at_line(name, vertex.line, "vertex normals need all of nx, ny and nz");
  }
  if (layout.colors && !(found[6] && found[7] && found[8])) {
    throw_parse_at_line(name, vertex.line, "vertex colours need all of red, green and blue");
  }
  return layout;
}

template <typename Source>
void read_vertices(Source& source, const PlyElement& element, const VertexLayout& layout,
                   Scan& scan) {
  scan.points.reserve(element.count);
  if (layout.normals) scan.normals.reserve(element.count);
  if (layout.colors) scan.colors.reserve(element.count);
  float v[9] = {};
  for (std::uint64_t row = 0; row < element.count; ++row) {
    source.begin_row(element, row);
    for (std::size_t i = 0; i < element.properties.size(); ++i) {
      const PlyProperty& p = element.properties[i];
      const int slot = layout.slots[i];
      if (slot < 0) {
        skip_property(source, p);
        continue;
      }
      const double value = source.value(p.type, p);
      if (slot < 6) {
        if (!std::isfinite(value)) {
          source.fail("non-finite " + p.name + " in vertex " + std::to_string(row));
        }
        if (std::fabs(value) > std::numeric_limits<float>::max()) {
          source.fail(p.name + " of vertex " + std::to_string(row) + " is out of float range");
        }
        v[slot] = static_cast<float>(value);
      } else {
        // Integer colours are 0..255; float colours are 0..1 and scaled.
        const bool integer = ply_is_integer(p.type);
        const double scaled = integer ? value : std::round(value * 255.0);
        if (!(value >= 0 && value <= (integer ? 255.0 : 1.0))) {
          source.fail("colour " + p.name + " of vertex " + std::to_string(row) +
                      " is out of range (" + (integer ? "0..255" : "0..1") + ")");
        }
        v[slot] = static_cast<float>(scaled);
      }
    }
    source.end_row();
    scan.points.emplace_back(v[0], v[1], v[2]);
    if (layout.normals) scan.normals.emplace_back(v[3], v[4], v[5]);
    if (layout.colors) {
      scan.colors.push_back({static_cast<std::uint8_t>(v[6]), static_cast<std::uint8_t>(v[7]),
                             static_cast<std::uint8_t>(v[8])});
    }
  }
}

// Polygons become triangle fans (v0 v1 v2, v0 v2 v3, ...).
template <typename Source>
void read_faces(Source& source, const PlyElement& element, std::size_t list,
                std::uint64_t vertex_count, Scan& scan) {
  // A triangle row takes 4 bytes or more in either format (a count and three indices): the
  // reservation stays within 3x the input, whatever the header claims.
  scan.triangles.reserve(scan.triangles.size() +
                         std::min<std::uint64_t>(element.count, source.remaining() / 4));
  for (std::uint64_t row = 0; row < element.count; ++row) {
    source.begin_row(element, row);
    for (std::size_t i = 0; i < element.properties.size(); ++i) {
      const PlyProperty& p = element.properties[i];
      if (i != list) {
        skip_property(source, p);
        continue;
      }
      const std::uint64_t n = list_count(source, p);
      if (n < 3) {
        source.fail("face " + std::to_string(row) + " has " + std::to_string(n) +
                    " vertices; at least 3 are needed");
      }
      std::uint32_t first = 0;
      std::uint32_t previous = 0;
      for (std::uint64_t k = 0; k < n; ++k) {
        const double index = source.value(p.type, p);
        // The vertex count may not be checked yet (faces first): cap it at what uint32 holds.
        if (index < 0 || index >= std::min(static_cast<double>(vertex_count), 4294967295.0)) {
          source.fail("face " + std::to_string(row) + ": vertex index " + integer_text(index) +
                      " out of range (" + std::to_string(vertex_count) + " vertices)");
        }
        const auto current = static_cast<std::uint32_t>(index);
        if (k == 0) first = current;
        if (k >= 2) scan.triangles.push_back({first, previous, current});
        previous = current;
      }
    }
    source.end_row();
  }
}

template <typename Source>
void read_body(Source& source, const PlyHeader& header, const std::string& name, Scan& scan) {
  const PlyElement* vertex = header.find("vertex");
  if (vertex == nullptr) throw_parse(name, "no vertex element in the header");
  const VertexLayout layout = vertex_layout(*vertex, name);
  for (const PlyElement& element : header.elements) {
    if (element.properties.empty() || element.count == 0) continue;  // nothing stored
    source.claim(element);
    if (&element == vertex) {
      read_vertices(source, element, layout, scan);
    } else if (element.name == "face") {
      std::optional<std::size_t> list;
      for (std::size_t i = 0; i < element.properties.size() && !list; ++i) {
        const std::string& n = element.properties[i].name;
        if (n == "vertex_indices" || n == "vertex_index") list = i;
      }
      if (!list) {
        throw_parse_at_line(name, element.line, "face element has no vertex_indices list");
      }
      const PlyProperty& p = element.properties[*list];
      if (!p.is_list || !ply_is_integer(p.type)) {
        throw_parse_at_line(name, element.line,
                            ply_quoted(p.name) + " must be a list of an integer type");
      }
      read_faces(source, element, *list, vertex->count, scan);
    } else {
      for (std::uint64_t row = 0; row < element.count; ++row) {
        source.begin_row(element, row);
        for (const PlyProperty& p : element.properties) skip_property(source, p);
        source.end_row();
      }
    }
  }
  source.finish();
}

}  // namespace

Scan read_ply(std::string_view bytes, const std::string& name) {
  TextCursor cursor(bytes, name, '\0');
  const PlyHeader header = parse_ply_header(bytes, cursor);
  Scan scan;
  if (header.format == PlyFormat::kAscii) {
    PlyAsciiSource source(cursor);
    read_body(source, header, name, scan);
  } else {
    PlyBinarySource source(bytes, header.body_offset, name,
                           header.format == PlyFormat::kBinaryBigEndian);
    read_body(source, header, name, scan);
  }
  validate_scan(scan, name);
  return scan;
}

}  // namespace mpuface::io
