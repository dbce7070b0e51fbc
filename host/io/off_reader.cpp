// Geomview OFF, text only: header `OFF`, `COFF`, `NOFF` or `CNOFF`, the counts `nv nf [ne]` (on
// the header line or the next one), nv vertex lines `x y z [nx ny nz] [r g b [a]]` and nf face
// lines `n i0 .. i(n-1) [colour]` with 0-based indices, fan-triangulated. Colours are integers
// 0..255 or floats 0..1 (a line with any non-integer component is read as floats); alpha and face
// colours are dropped. Normals are scaled to unit length; with a zero one the scan gets none.
// 4OFF, nOFF, ST (texture) variants and binary OFF are refused.
#include <algorithm>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "mpuface/error.hpp"
#include "reader_util.hpp"
#include "readers.hpp"
#include "text_cursor.hpp"

namespace mpuface::io {
namespace {

// Smallest possible vertex line "0 0 0\n" and face line "3 0 0 0\n".
constexpr std::uint64_t kMinVertexBytes = 6;
constexpr std::uint64_t kMinFaceBytes = 8;

std::string_view first_line(std::string_view bytes) {
  return bytes.substr(0, std::min(bytes.find('\n'), std::size_t{256}));
}

// Binary OFF holds non-text bytes; say so before require_text() calls them non-text.
void refuse_binary(std::string_view bytes, const std::string& name) {
  std::vector<std::string_view> f;
  split_fields(first_line(bytes), {}, f);
  if (f.size() >= 2 && f[0].ends_with("OFF") && f[1] == "BINARY") {
    throw_parse_at_line(name, 1, "binary OFF is not supported (only text OFF)");
  }
}

Rgb read_color(std::span<const std::string_view> c, const LineReader& lines) {
  bool integers = true;
  for (const std::string_view token : c) {
    std::int64_t unused = 0;
    integers = integers && parse_int(token, unused);
  }
  Rgb rgb{};
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (integers) {
      const std::int64_t value = lines.to_int(c[i], "colour component");
      if (value < 0 || value > 255) {
        lines.fail("colour component " + quoted(c[i]) + " outside 0..255");
      }
      if (i < 3) rgb[i] = static_cast<std::uint8_t>(value);
    } else {
      const double value = lines.to_double(c[i], "colour component");
      if (value < 0 || value > 1) lines.fail("colour component " + quoted(c[i]) + " outside 0..1");
      if (i < 3) rgb[i] = unit_to_byte(value);
    }
  }
  return rgb;
}

// What the header declares: colours and normals (from the magic word) and the counts.
struct OffHeader {
  bool colors = false;
  bool normals = false;
  std::uint64_t vertices = 0;  // at least 1
  std::uint64_t faces = 0;
};

// The magic word, then the counts `nv nf [ne]` on the same line or the next one. The counts must
// fit into the bytes left.
OffHeader read_header(LineReader& lines, const TextCursor& cursor) {
  std::vector<std::string_view> f;
  if (!lines.next(f)) throw_parse(cursor.name(), "empty file, expected an OFF header");

  const std::string_view magic = f[0];
  OffHeader header;
  header.colors = magic == "COFF" || magic == "CNOFF";
  header.normals = magic == "NOFF" || magic == "CNOFF";
  if (!header.colors && !header.normals && magic != "OFF") {
    if (magic.ends_with("OFF") && magic.size() <= 8) {
      lines.fail(quoted(magic) + " files are not supported (only OFF, COFF, NOFF and CNOFF)");
    }
    lines.fail("expected an OFF header (OFF, COFF, NOFF or CNOFF), found " + quoted(magic));
  }
  std::vector<std::string_view> counts(f.begin() + 1, f.end());
  if (counts.empty()) {
    if (!lines.next(f)) lines.fail("unexpected end of file, expected 'vertices faces edges'");
    counts = f;
  }
  if (counts.size() < 2 || counts.size() > 3) {
    lines.fail("expected the counts 'vertices faces edges', found " +
               std::to_string(counts.size()) + " values");
  }
  const std::int64_t nv = lines.to_int(counts[0], "vertex count");
  const std::int64_t nf = lines.to_int(counts[1], "face count");
  if (counts.size() == 3) lines.to_int(counts[2], "edge count");  // checked, unused
  if (nv < 0 || nf < 0) lines.fail("negative vertex or face count");
  if (nv == 0) lines.fail("no vertices (the header says 0)");
  header.vertices = static_cast<std::uint64_t>(nv);
  header.faces = static_cast<std::uint64_t>(nf);
  require_claim(header.vertices, kMinVertexBytes, cursor.remaining(), "vertices", cursor);
  require_claim(header.faces, kMinFaceBytes, cursor.remaining(), "faces", cursor);
  require_claim(header.vertices * kMinVertexBytes + header.faces * kMinFaceBytes, 1,
                cursor.remaining(), "bytes of vertices and faces", cursor);
  return header;
}

// Vertex lines `x y z [nx ny nz] [r g b [a]]`, as the header says.
void read_vertices(LineReader& lines, const OffHeader& header, Scan& scan) {
  scan.points.reserve(header.vertices);
  if (header.normals) scan.normals.reserve(header.vertices);
  if (header.colors) scan.colors.reserve(header.vertices);
  const std::size_t base = header.normals ? 6 : 3;
  std::vector<std::string_view> f;
  for (std::uint64_t i = 0; i < header.vertices; ++i) {
    if (!lines.next(f)) {
      lines.fail("unexpected end of file: the header claims " + std::to_string(header.vertices) +
                 " vertices, found " + std::to_string(i));
    }
    const bool ok = header.colors ? f.size() == base + 3 || f.size() == base + 4 : f.size() == base;
    if (!ok) {
      lines.fail("vertex " + std::to_string(i) + ": expected " + std::to_string(base) +
                 (header.colors ? " values and 3 or 4 colour components" : " values") + ", found " +
                 std::to_string(f.size()));
    }
    scan.points.push_back(lines.to_vector(&f[0], "x coordinate", "y coordinate", "z coordinate"));
    if (header.normals) {
      scan.normals.push_back(lines.to_vector(&f[3], "normal x", "normal y", "normal z"));
    }
    if (header.colors) {
      scan.colors.push_back(read_color(std::span(f).subspan(base), lines));
    }
  }
}

// Face lines `n i0 .. i(n-1) [colour]`, fan-triangulated.
void read_faces(LineReader& lines, const OffHeader& header, Scan& scan) {
  scan.triangles.reserve(header.faces);
  std::vector<std::string_view> f;
  std::vector<std::uint32_t> polygon;
  for (std::uint64_t i = 0; i < header.faces; ++i) {
    if (!lines.next(f)) {
      lines.fail("unexpected end of file: the header claims " + std::to_string(header.faces) +
                 " faces, found " + std::to_string(i));
    }
    const std::int64_t n = lines.to_int(f[0], "face vertex count");
    if (n < 3) lines.fail("face with " + std::to_string(n) + " vertices (at least 3 needed)");
    if (static_cast<std::uint64_t>(n) > f.size() - 1) {
      lines.fail("face claims " + std::to_string(n) + " vertices but lists " +
                 std::to_string(f.size() - 1) + " values");
    }
    polygon.clear();
    for (std::size_t k = 1; k <= static_cast<std::size_t>(n); ++k) {
      const std::int64_t v = lines.to_int(f[k], "vertex index");
      if (v < 0 || static_cast<std::uint64_t>(v) >= header.vertices) {
        lines.fail("vertex index " + quoted(f[k]) + " out of range (" +
                   std::to_string(header.vertices) + " vertices)");
      }
      polygon.push_back(static_cast<std::uint32_t>(v));
    }
    fan_triangulate(polygon, scan.triangles);  // any face colour after the indices is dropped
  }
}

}  // namespace

Scan read_off(std::string_view bytes, const std::string& name) {
  refuse_binary(bytes, name);
  TextCursor cursor(bytes, name);
  cursor.require_text();
  LineReader lines(cursor);
  const OffHeader header = read_header(lines, cursor);
  Scan scan;
  read_vertices(lines, header, scan);
  read_faces(lines, header, scan);
  std::vector<std::string_view> f;
  if (lines.next(f)) {
    lines.fail("unexpected data " + quoted(f[0]) + " after the " + std::to_string(header.faces) +
               " faces the header claims");
  }
  if (!make_unit(scan.normals)) scan.normals.clear();
  validate_scan(scan, name);
  return scan;
}

}  // namespace mpuface::io
