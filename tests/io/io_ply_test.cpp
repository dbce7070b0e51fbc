#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "io/readers.hpp"
#include "mpuface/scan_io.hpp"
#include "test_util.hpp"

namespace mpuface::io {
namespace {

using mpuface::testing::expect_error;

// Appends `value` to `out` in the given byte order.
template <typename T>
void put(std::string& out, T value, bool big_endian = false) {
  unsigned char raw[sizeof(T)];
  std::memcpy(raw, &value, sizeof(T));
  const bool swap = big_endian != (std::endian::native == std::endian::big);
  for (std::size_t i = 0; i < sizeof(T); ++i) {
    out.push_back(static_cast<char>(raw[swap ? sizeof(T) - 1 - i : i]));
  }
}

std::string binary_header(const std::string& elements, bool big_endian = false) {
  return std::string("ply\nformat ") + (big_endian ? "binary_big_endian" : "binary_little_endian") +
         " 1.0\n" + elements + "end_header\n";
}

Scan sample_scan() {
  Scan scan;
  scan.points = {{0.1f, -2.5e-7f, 123456.789f},
                 {std::numeric_limits<float>::max(), -0.0f, 1e-40f},
                 {3.14159265f, 2.71828183f, -1.0f / 3.0f},
                 {1.0f, 2.0f, 3.0f}};
  scan.normals = {{0, 0, 1}, {0.6f, 0.8f, 0}, {-0.57735027f, 0.57735027f, 0.57735027f}, {1, 0, 0}};
  scan.colors = {{0, 128, 255}, {1, 2, 3}, {255, 255, 255}, {9, 99, 199}};
  scan.triangles = {{0, 1, 2}, {2, 3, 0}};
  return scan;
}

void expect_same(const Scan& a, const Scan& b) {
  ASSERT_EQ(a.points.size(), b.points.size());
  for (std::size_t i = 0; i < a.points.size(); ++i) {
    EXPECT_EQ(a.points[i], b.points[i]) << "point " << i;
  }
  EXPECT_EQ(a.normals, b.normals);
  EXPECT_EQ(a.colors, b.colors);
  EXPECT_EQ(a.triangles, b.triangles);
}

TEST(PlyIo, BinaryRoundTripIsExact) {
  const Scan scan = sample_scan();
  const std::string bytes = write_ply(scan, true);
  EXPECT_EQ(bytes.rfind("ply\nformat binary_little_endian 1.0\n", 0), 0u);
  EXPECT_NE(bytes.find("property list uchar int vertex_indices\n"), std::string::npos);
  EXPECT_EQ(bytes.size(), bytes.find("end_header\n") + 11 + 4 * 27 + 2 * 13);
  expect_same(read_ply(bytes, "rt.ply"), scan);
}

TEST(PlyIo, AsciiRoundTripIsExact) {
  const Scan scan = sample_scan();
  const std::string text = write_ply(scan, false);
  EXPECT_NE(text.find("format ascii 1.0\n"), std::string::npos);
  EXPECT_NE(text.find("\n0.1 -2.5e-07 123456.79 0 0 1 0 128 255\n"), std::string::npos) << text;
  expect_same(read_ply(text, "rt.ply"), scan);
}

TEST(PlyIo, BarePointsWriteOnlyCoordinates) {
  Scan scan;
  scan.points = {{1, 2, 3}, {4, 5, 6}};
  for (const bool binary : {true, false}) {
    const std::string bytes = write_ply(scan, binary);
    EXPECT_EQ(bytes.find("nx"), std::string::npos);
    EXPECT_EQ(bytes.find("red"), std::string::npos);
    EXPECT_EQ(bytes.find("element face"), std::string::npos);
    expect_same(read_ply(bytes, "bare.ply"), scan);
  }
  expect_same(read_ply(write_ply(Scan{}, true), "empty.ply"), Scan{});
}

TEST(PlyIo, BigEndianMixedTypes) {
  std::string bytes = binary_header(
      "element vertex 3\nproperty double x\nproperty float y\nproperty short z\n"
      "property float32 nx\nproperty float32 ny\nproperty float32 nz\n"
      "element face 1\nproperty list uint8 uint32 vertex_indices\n",
      true);
  const float normal[3] = {0, 0, 1};
  for (int i = 0; i < 3; ++i) {
    put<double>(bytes, 1.5 * i, true);
    put<float>(bytes, -2.0f * i, true);
    put<std::int16_t>(bytes, static_cast<std::int16_t>(-300 + i), true);
    for (const float n : normal) put<float>(bytes, n, true);
  }
  put<std::uint8_t>(bytes, 3, true);
  for (const std::uint32_t v : {2u, 1u, 0u}) put<std::uint32_t>(bytes, v, true);
  const Scan scan = read_ply(bytes, "be.ply");
  ASSERT_EQ(scan.points.size(), 3u);
  EXPECT_EQ(scan.points[2], Eigen::Vector3f(3.0f, -4.0f, -298.0f));
  EXPECT_EQ(scan.normals[1], Eigen::Vector3f(0, 0, 1));
  ASSERT_EQ(scan.triangles.size(), 1u);
  EXPECT_EQ(scan.triangles[0], (Triangle{2, 1, 0}));
}

TEST(PlyIo, AsciiAnyOrderExtraPropertiesAndFloatColours) {
  const Scan scan = read_ply(
      "ply\r\nformat ascii 1.0\r\ncomment hello\r\nobj_info scanner 7\r\nelement vertex 2\r\n"
      "property float z\r\nproperty float red\r\nproperty list uchar int junk\r\n"
      "property float green\r\nproperty double x\r\nproperty uchar alpha\r\n"
      "property float blue\r\nproperty int y\r\nend_header\r\n"
      "3 1 2 7 8 0.5 1.5 255 0 -2\r\n\r\n6 0 0 0 4 1 1 5\r\n",
      "order.ply");
  ASSERT_EQ(scan.points.size(), 2u);
  EXPECT_EQ(scan.points[0], Eigen::Vector3f(1.5f, -2.0f, 3.0f));
  EXPECT_EQ(scan.points[1], Eigen::Vector3f(4.0f, 5.0f, 6.0f));
  EXPECT_FALSE(scan.has_normals());
  EXPECT_EQ(scan.colors[0], (Rgb{255, 128, 0}));
  EXPECT_EQ(scan.colors[1], (Rgb{0, 0, 255}));
}

TEST(PlyIo, BinaryExtraPropertiesAndListsAreSkipped) {
  std::string bytes = binary_header(
      "element vertex 2\nproperty list ushort double history\nproperty float x\n"
      "property uchar quality\nproperty float y\nproperty float z\nproperty uchar red\n"
      "property uchar green\nproperty uchar blue\n");
  for (int i = 0; i < 2; ++i) {
    put<std::uint16_t>(bytes, static_cast<std::uint16_t>(i + 1));
    for (int k = 0; k <= i; ++k) put<double>(bytes, 99.0);
    put<float>(bytes, 1.0f + i);
    put<std::uint8_t>(bytes, 42);
    put<float>(bytes, 2.0f + i);
    put<float>(bytes, 3.0f + i);
    for (const std::uint8_t c : {10, 20, 30}) put<std::uint8_t>(bytes, c);
  }
  const Scan scan = read_ply(bytes, "extra.ply");
  ASSERT_EQ(scan.points.size(), 2u);
  EXPECT_EQ(scan.points[1], Eigen::Vector3f(2, 3, 4));
  EXPECT_EQ(scan.colors[1], (Rgb{10, 20, 30}));
}

TEST(PlyIo, PolygonsBecomeFans) {
  const Scan scan = read_ply(
      "ply\nformat ascii 1.0\nelement vertex 5\nproperty float x\nproperty float y\n"
      "property float z\nelement face 3\nproperty uchar flags\nproperty list uchar uint "
      "vertex_index\nend_header\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n0.5 2 0\n"
      "7 4 0 1 2 3\n0 5 0 1 2 4 3\n1 3 4 3 2\n",
      "poly.ply");
  const std::vector<Triangle> expected = {{0, 1, 2}, {0, 2, 3}, {0, 1, 2},
                                          {0, 2, 4}, {0, 4, 3}, {4, 3, 2}};
  EXPECT_EQ(scan.triangles, expected);
}

TEST(PlyIo, UnknownElementsAreSkippedInAscii) {
  const Scan scan = read_ply(
      "ply\nformat ascii 1.0\nelement material 1\nproperty uchar ambient_red\n"
      "property float shininess\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nelement edge 2\nproperty list int int chain\nproperty int vertex1\n"
      "element face 1\nproperty list uchar int vertex_indices\nelement empty 4\nend_header\n"
      "3 0.5\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2 7\n0 9\n3 0 1 2\n",
      "unknown.ply");
  EXPECT_EQ(scan.points.size(), 3u);
  EXPECT_EQ(scan.triangles, (std::vector<Triangle>{{0, 1, 2}}));
}

TEST(PlyIo, UnknownElementsAreSkippedInBinary) {
  std::string bytes = binary_header(
      "element vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
      "element edge 2\nproperty int vertex1\nproperty list int short chain\n"
      "element face 1\nproperty list uchar int vertex_indices\n");
  for (int i = 0; i < 9; ++i) put<float>(bytes, static_cast<float>(i));
  put<std::int32_t>(bytes, 0);
  put<std::int32_t>(bytes, 3);
  for (const std::int16_t v : {1, 2, 3}) put<std::int16_t>(bytes, v);
  put<std::int32_t>(bytes, 1);
  put<std::int32_t>(bytes, 0);
  put<std::uint8_t>(bytes, 3);
  for (const std::int32_t v : {2, 1, 0}) put<std::int32_t>(bytes, v);
  const Scan scan = read_ply(bytes, "unknown.ply");
  EXPECT_EQ(scan.points[2], Eigen::Vector3f(6, 7, 8));
  EXPECT_EQ(scan.triangles, (std::vector<Triangle>{{2, 1, 0}}));
}

struct BadCase {
  const char* label;
  std::string bytes;
  std::string fragment;
};

constexpr const char* kXyz = "property float x\nproperty float y\nproperty float z\n";

std::string ascii(const std::string& elements, const std::string& body) {
  return "ply\nformat ascii 1.0\n" + elements + "end_header\n" + body;
}

std::string binary_vertices(std::uint64_t claimed, std::size_t floats) {
  std::string bytes = binary_header("element vertex " + std::to_string(claimed) + "\n" + kXyz);
  for (std::size_t i = 0; i < floats; ++i) put<float>(bytes, 1.0f);
  return bytes;
}

std::vector<BadCase> bad_cases() {
  const std::string v1 = std::string("element vertex 1\n") + kXyz;
  const std::string v3f1 = std::string("element vertex 3\n") + kXyz +
                           "element face 1\nproperty list char int vertex_indices\n";
  const std::string points3 = "0 0 0\n1 0 0\n0 1 0\n";
  std::vector<BadCase> cases = {
      {"empty", "", "bad.ply: empty file"},
      {"not ply", "plx\nformat ascii 1.0\n", "line 1: not a PLY file"},
      {"bad format", "ply\nformat binary_middle_endian 1.0\nend_header\n",
       "line 2: unknown format 'binary_middle_endian'"},
      {"bad version", "ply\nformat ascii 2.0\nend_header\n", "unsupported PLY version '2.0'"},
      {"no format", "ply\nelement vertex 0\nend_header\n", "missing format line"},
      {"unknown type", ascii("element vertex 1\nproperty float128 x\n", ""),
       "line 4: unknown property type 'float128'"},
      {"float list count", ascii("element face 1\nproperty list float int vertex_indices\n", ""),
       "list count type 'float' is not an integer type"},
      {"unknown keyword", ascii("elephant vertex 1\n", ""), "unknown header keyword 'elephant'"},
      {"property first", ascii("property float x\n", ""), "line 3: property before any element"},
      {"missing end_header", "ply\nformat ascii 1.0\nelement vertex 1\n" + std::string(kXyz),
       "line 6: missing end_header"},
      {"count not integer", ascii("element vertex many\n", ""),
       "element count 'many' is not a non-negative integer"},
      {"negative count", ascii("element vertex -3\n", ""), "element count '-3'"},
      {"duplicate property", ascii("element vertex 1\nproperty float x\nproperty int x\n", ""),
       "duplicate property 'x'"},
      {"missing z", ascii("element vertex 1\nproperty float x\nproperty float y\n", "1 2\n"),
       "line 3: vertex element lacks property 'z'"},
      {"partial normals", ascii(v1 + "property float nx\n", "0 0 0 1\n"), "nx, ny and nz"},
      {"no vertex element", ascii("element face 0\n", ""), "no vertex element"},
      {"no index list", ascii(v1 + "element face 1\nproperty int a\n", "0 0 0\n1\n"),
       "face element has no vertex_indices list"},
      {"nan ascii", ascii(v1, "nan 0 0\n"), "line 8: non-finite x in vertex 0"},
      {"inf ascii", ascii(v1, "0 -inf 0\n"), "line 8: non-finite y in vertex 0"},
      {"out of float range",
       ascii("element vertex 1\nproperty double x\nproperty float y\n"
             "property float z\n",
             "1e300 0 0\n"),
       "x of vertex 0 is out of float range"},
      {"float overflow token", ascii(v1, "1e39 0 0\n"), "'x' value '1e39' is out of range"},
      {"not a number", ascii(v1, "0 zero 0\n"), "expected a number for 'y', found 'zero'"},
      {"trailing junk", ascii(v1, "0 0 0 7\n"), "line 8: trailing junk '7' at the end of a vertex"},
      {"too few values", ascii(v1, "10 20\n"), "too few values in vertex row: missing 'z'"},
      {"missing rows",
       ascii(std::string("element vertex 3\n") + kXyz, "0 0 0\n10000 10000 10000\n"),
       "unexpected end of file in vertex row 2 of 3"},
      {"data after last element", ascii(v1, "0 0 0\n1 1 1\n"), "after the last element"},
      {"ascii count beyond file", ascii(std::string("element vertex 1000000\n") + kXyz, points3),
       "header claims 1000000 vertex rows"},
      {"index out of range", ascii(v3f1, points3 + "3 0 1 3\n"),
       "line 13: face 0: vertex index 3 out of range (3 vertices)"},
      {"faces before a huge vertex count",
       ascii(
           "element face 1\nproperty list uchar uint vertex_indices\nelement vertex 9000000000\n" +
               std::string(kXyz),
           "3 0 1 5000000000\n"),
       "vertex index 5000000000 out of range (9000000000 vertices)"},
      {"negative index", ascii(v3f1, points3 + "3 0 -1 2\n"), "vertex index -1 out of range"},
      {"negative list count", ascii(v3f1, points3 + "-1 0 1 2\n"), "negative list count -1"},
      {"two-vertex face", ascii(v3f1, points3 + "2 0 1\n"), "has 2 vertices; at least 3"},
      {"huge ascii list", ascii(v3f1, points3 + "3 0 1\n"), "too few values in face row"},
      {"colour range",
       ascii(v1 + "property float red\nproperty float green\nproperty float blue\n",
             "0 0 0 1.5 0 0\n"),
       "colour red of vertex 0 is out of range (0..1)"},
      {"non-text header", "ply\nformat ascii 1.0\ncomment \x01\nend_header\n",
       "byte 29 (line 3): non-text byte 0x01"},
      {"non-text ascii body", ascii(v1, std::string("0 0 0\x7f\n")), "non-text byte 0x7f"},
      {"truncated binary rows", binary_vertices(2, 5),
       "bad.ply: byte " + std::to_string(binary_vertices(2, 0).size()) +
           ": truncated: header claims 2 vertex rows of at least 12 bytes but only 20 bytes"},
      {"binary count beyond file", binary_vertices(4000000000ull, 3),
       "header claims 4000000000 vertex rows"},
  };

  // Binary cases whose byte offsets are computed from the header size.
  const std::string face_header =
      binary_header("element vertex 3\n" + std::string(kXyz) +
                    "element face 1\nproperty list int uint vertex_indices\n");
  std::string body = face_header;
  for (int i = 0; i < 9; ++i) put<float>(body, 0.0f);
  const std::string faces_at = std::to_string(body.size());

  std::string truncated_list = body;
  put<std::int32_t>(truncated_list, 3);
  put<std::uint32_t>(truncated_list, 0);
  put<std::uint32_t>(truncated_list, 1);
  cases.push_back({"truncated list", truncated_list,
                   "byte " + std::to_string(body.size() + 4) +
                       ": truncated: list of 3 items needs 12 bytes, only 8 left"});

  std::string absurd_list = body;
  put<std::int32_t>(absurd_list, std::numeric_limits<std::int32_t>::max());
  put<std::uint32_t>(absurd_list, 0);
  cases.push_back({"absurd binary list", absurd_list, "truncated: list of 2147483647 items"});

  std::string negative_list = body;
  put<std::int32_t>(negative_list, -5);
  cases.push_back({"negative binary list", negative_list,
                   "byte " + faces_at + ": negative list count -5 for 'vertex_indices'"});

  std::string bad_index = body;
  put<std::int32_t>(bad_index, 3);
  for (const std::uint32_t v : {0u, 4000000000u, 1u}) put<std::uint32_t>(bad_index, v);
  cases.push_back({"binary index out of range", bad_index,
                   "byte " + std::to_string(body.size() + 8) +
                       ": face 0: vertex index 4000000000 out of range"});

  std::string nan = binary_header("element vertex 1\n" + std::string(kXyz));
  const std::string nan_at = std::to_string(nan.size() + 8);
  put<float>(nan, 0.0f);
  put<float>(nan, 0.0f);
  put<float>(nan, std::numeric_limits<float>::quiet_NaN());
  cases.push_back({"binary nan", nan, "byte " + nan_at + ": non-finite z in vertex 0"});

  std::string inf = binary_header("element vertex 1\n" + std::string(kXyz), true);
  put<float>(inf, std::numeric_limits<float>::infinity(), true);
  put<float>(inf, 0.0f, true);
  put<float>(inf, 0.0f, true);
  cases.push_back({"binary inf", inf, "non-finite x in vertex 0"});
  return cases;
}

TEST(PlyIo, MalformedInputIsRefusedWithContext) {
  for (const BadCase& c : bad_cases()) {
    SCOPED_TRACE(c.label);
    expect_error([&] { read_ply(c.bytes, "bad.ply"); }, ErrorKind::kParse, c.fragment);
    expect_error([&] { read_ply(c.bytes, "bad.ply"); }, ErrorKind::kParse, "bad.ply: ");
  }
}

TEST(PlyIo, BinaryBodyMayHoldAnyByte) {
  std::string bytes = binary_header("element vertex 1\n" + std::string(kXyz));
  put<std::uint32_t>(bytes, 0x0000007fu);  // a denormal whose bytes include DEL and NUL
  put<float>(bytes, 0.0f);
  put<float>(bytes, 0.0f);
  const Scan scan = read_ply(bytes, "bin.ply");
  EXPECT_EQ(scan.points[0].x(), std::bit_cast<float>(0x0000007fu));
}

TEST(PlyIo, ReadsThroughScanIo) {
  const auto dir = mpuface::testing::temp_dir("");
  const Scan scan = sample_scan();
  for (const bool binary : {true, false}) {
    const auto path = dir / (binary ? "b.ply" : "a.ply");
    write_scan(scan, path, WriteOptions{binary});
    expect_same(read_scan(path), scan);
  }
  // No known extension: the "ply" magic line picks the reader.
  const auto sniffed = dir / "scan.dat";
  mpuface::testing::write_file(sniffed, write_ply(scan, true));
  expect_same(read_scan(sniffed), scan);
  expect_same(parse_scan(write_ply(scan, false), ScanFormat::kPly, "mem.ply"), scan);

  const auto bad = dir / "bad.ply";
  mpuface::testing::write_file(bad, ascii(std::string("element vertex 1\n") + kXyz, "10 20\n"));
  expect_error([&] { read_scan(bad); }, ErrorKind::kParse, bad.string() + ": line 8: too few");
}

}  // namespace
}  // namespace mpuface::io
