#include "pcd_header.hpp"

#include <array>
#include <cmath>
#include <string_view>

#include "mpuface/error.hpp"
#include "reader_util.hpp"

namespace mpuface::io {

namespace {

constexpr std::int64_t kMaxSide = std::int64_t{1} << 31;  // POINTS must fit a uint32 index
constexpr std::int64_t kMaxCount = 1 << 16;               // values in one field
// One point's record; with POINTS below 2^31 the data's size stays far from overflowing.
constexpr std::size_t kMaxRecordBytes = std::size_t{1} << 24;
constexpr std::array<std::string_view, 9> kKeywords = {
    "VERSION", "FIELDS", "SIZE", "TYPE", "COUNT", "WIDTH", "HEIGHT", "VIEWPOINT", "POINTS"};

// The header lines by keyword, with their values and line numbers (0: absent).
struct HeaderLines {
  std::array<std::vector<std::string>, kKeywords.size()> values;
  std::array<std::uint64_t, kKeywords.size()> line{};

  int find(std::string_view keyword) const {
    for (std::size_t k = 0; k < kKeywords.size(); ++k) {
      if (kKeywords[k] == keyword) return static_cast<int>(k);
    }
    return -1;
  }
  const std::vector<std::string>& operator[](std::string_view keyword) const {
    return values[static_cast<std::size_t>(find(keyword))];
  }
  std::uint64_t line_of(std::string_view keyword) const {
    return line[static_cast<std::size_t>(find(keyword))];
  }
};

PcdData data_kind(const LineReader& lines, const std::vector<std::string_view>& f) {
  if (f.size() != 2) lines.fail("expected 'DATA ascii', 'DATA binary' or 'DATA binary_compressed'");
  if (f[1] == "ascii") return PcdData::kAscii;
  if (f[1] == "binary") return PcdData::kBinary;
  if (f[1] == "binary_compressed") return PcdData::kBinaryCompressed;
  lines.fail("unknown DATA encoding " + quoted(f[1]) + " (ascii, binary or binary_compressed)");
}

// Every keyword line up to DATA, each at most once; the DATA line's encoding.
PcdData collect_lines(LineReader& lines, HeaderLines& h) {
  std::vector<std::string_view> f;
  while (lines.next(f)) {
    if (f[0] == "DATA") return data_kind(lines, f);
    const int k = h.find(f[0]);
    if (k < 0) lines.fail("unknown PCD header line " + quoted(f[0]));
    const auto slot = static_cast<std::size_t>(k);
    if (h.line[slot] != 0) {
      lines.fail(std::string(kKeywords[slot]) + " appears twice (first on line " +
                 std::to_string(h.line[slot]) + ")");
    }
    if (f.size() < 2) lines.fail(std::string(kKeywords[slot]) + " has no value");
    h.line[slot] = lines.line();
    for (std::size_t i = 1; i < f.size(); ++i) h.values[slot].emplace_back(f[i]);
  }
  throw_parse(lines.name(), "the PCD header has no DATA line");
}

[[noreturn]] void fail_at(const LineReader& lines, std::uint64_t line, const std::string& what) {
  throw_parse_at_line(lines.name(), line, what);
}

std::int64_t integer(const LineReader& lines, const HeaderLines& h, std::string_view keyword,
                     const std::string& token, std::int64_t max) {
  std::int64_t value = 0;
  if (!parse_int(token, value) || value < 0 || value > max) {
    fail_at(lines, h.line_of(keyword),
            std::string(keyword) + " value " + quoted(token) + " is not an integer in 0.." +
                std::to_string(max));
  }
  return value;
}

std::int64_t single(const LineReader& lines, const HeaderLines& h, std::string_view keyword) {
  if (h.line_of(keyword) == 0)
    throw_parse(lines.name(), "the PCD header lacks " + std::string(keyword));
  if (h[keyword].size() != 1) {
    fail_at(lines, h.line_of(keyword), std::string(keyword) + " needs one value");
  }
  return integer(lines, h, keyword, h[keyword][0], kMaxSide);
}

void check_version(const LineReader& lines, const HeaderLines& h) {
  if (h.line_of("VERSION") == 0) return;
  const std::string& v = h["VERSION"][0];
  if (v != "0.7" && v != ".7" && v != "0.6" && v != ".6" && v != "0.5" && v != ".5") {
    fail_at(lines, h.line_of("VERSION"), "unsupported PCD version " + quoted(v) + " (0.5 to 0.7)");
  }
}

// FIELDS with SIZE, TYPE and COUNT, each field's binary offset.
void read_fields(const LineReader& lines, const HeaderLines& h, PcdHeader& out) {
  for (const char* k : {"FIELDS", "SIZE", "TYPE"}) {
    if (h.line_of(k) == 0) throw_parse(lines.name(), std::string("the PCD header lacks ") + k);
  }
  const std::vector<std::string>& names = h["FIELDS"];
  const bool counted = h.line_of("COUNT") != 0;
  for (const char* k : {"SIZE", "TYPE", "COUNT"}) {
    if ((counted || k[0] != 'C') && h[k].size() != names.size()) {
      fail_at(lines, h.line_of(k),
              std::string(k) + " has " + std::to_string(h[k].size()) + " values for " +
                  std::to_string(names.size()) + " FIELDS");
    }
  }
  for (std::size_t i = 0; i < names.size(); ++i) {
    PcdField field;
    field.name = names[i];
    for (const PcdField& other : out.fields) {
      if (!field.padding() && other.name == field.name) {
        fail_at(lines, h.line_of("FIELDS"), "field " + quoted(field.name) + " appears twice");
      }
    }
    const std::string& type = h["TYPE"][i];
    if (type != "F" && type != "I" && type != "U") {
      fail_at(lines, h.line_of("TYPE"),
              "TYPE " + quoted(type) + " of field " + quoted(field.name) + " is not F, I or U");
    }
    field.type = type[0];
    field.size = static_cast<std::uint32_t>(integer(lines, h, "SIZE", h["SIZE"][i], 8));
    const bool sized = field.size == 4 || field.size == 8 ||
                       (field.type != 'F' && (field.size == 1 || field.size == 2));
    if (!sized) {
      fail_at(lines, h.line_of("SIZE"),
              "SIZE " + std::to_string(field.size) + " of " + type + " field " +
                  quoted(field.name) + " (F: 4 or 8; I, U: 1, 2, 4 or 8)");
    }
    if (counted) {
      field.count =
          static_cast<std::uint32_t>(integer(lines, h, "COUNT", h["COUNT"][i], kMaxCount));
      if (field.count == 0) {
        fail_at(lines, h.line_of("COUNT"), "COUNT of field " + quoted(field.name) + " is 0");
      }
    }
    field.offset = out.record_bytes;
    out.record_bytes += field.bytes();
    out.fields.push_back(std::move(field));
    if (out.record_bytes > kMaxRecordBytes) {
      fail_at(lines, h.line_of("FIELDS"),
              "a point of more than " + std::to_string(kMaxRecordBytes) + " bytes");
    }
  }
}

// The indices of x y z and normal_x normal_y normal_z, which must be single floats.
void find_coordinates(const LineReader& lines, const HeaderLines& h, PcdHeader& out) {
  static constexpr const char* kNames[6] = {"x", "y", "z", "normal_x", "normal_y", "normal_z"};
  for (std::size_t i = 0; i < out.fields.size(); ++i) {
    for (int s = 0; s < 6; ++s) {
      if (out.fields[i].name != kNames[s]) continue;
      const PcdField& f = out.fields[i];
      if (f.type != 'F' || f.count != 1) {
        fail_at(lines, h.line_of("FIELDS"),
                "field " + quoted(f.name) + " must be a float (TYPE F, SIZE 4 or 8, COUNT 1)");
      }
      (s < 3 ? out.xyz[s] : out.normal[s - 3]) = static_cast<int>(i);
    }
  }
  for (int s = 0; s < 3; ++s) {
    if (out.xyz[s] < 0) {
      fail_at(lines, h.line_of("FIELDS"),
              std::string("no field '") + kNames[s] + "' (x y z are needed)");
    }
  }
  const int normals = (out.normal[0] >= 0) + (out.normal[1] >= 0) + (out.normal[2] >= 0);
  if (normals != 0 && normals != 3) {
    fail_at(lines, h.line_of("FIELDS"), "normals need all of normal_x, normal_y and normal_z");
  }
}

void read_viewpoint(const LineReader& lines, const HeaderLines& h, PcdHeader& out) {
  if (h.line_of("VIEWPOINT") == 0) return;
  const std::vector<std::string>& v = h["VIEWPOINT"];
  if (v.size() != 7) {
    fail_at(lines, h.line_of("VIEWPOINT"),
            "VIEWPOINT needs 7 values (tx ty tz qw qx qy qz), found " + std::to_string(v.size()));
  }
  for (int i = 0; i < 3; ++i) {
    double value = 0;
    if (!parse_double(v[i], value) || !std::isfinite(value) || std::fabs(value) > 1e30) {
      fail_at(lines, h.line_of("VIEWPOINT"),
              "VIEWPOINT value " + quoted(v[i]) + " is not a finite number");
    }
    out.viewpoint[i] = static_cast<float>(value);
  }
}

}  // namespace

PcdHeader read_pcd_header(TextCursor& cursor) {
  LineReader lines(cursor);
  HeaderLines h;
  PcdHeader out;
  out.data = collect_lines(lines, h);
  out.data_offset = cursor.offset();
  check_version(lines, h);
  read_fields(lines, h, out);
  find_coordinates(lines, h, out);
  read_viewpoint(lines, h, out);
  out.width = static_cast<std::uint64_t>(single(lines, h, "WIDTH"));
  out.height = static_cast<std::uint64_t>(single(lines, h, "HEIGHT"));
  out.points = static_cast<std::uint64_t>(single(lines, h, "POINTS"));
  if (out.points != out.width * out.height) {
    fail_at(lines, h.line_of("POINTS"),
            "POINTS " + std::to_string(out.points) + " is not WIDTH x HEIGHT = " +
                std::to_string(out.width) + " x " + std::to_string(out.height));
  }
  return out;
}

}  // namespace mpuface::io
