#include <charconv>
#include <string>
#include <vector>

#include "io/readers.hpp"
#include "mpuface/scan_io.hpp"
#include "test_util.hpp"

namespace mpuface::io {
namespace {

using mpuface::testing::expect_error;

template <typename T>
std::string num(T value) {
  char buf[64];
  const auto result = std::to_chars(buf, buf + sizeof buf, value);
  return std::string(buf, result.ptr);
}

Scan sample_scan(bool normals, bool colors) {
  Scan scan;
  for (int i = 0; i < 5; ++i) {
    const auto f = static_cast<float>(i);
    scan.points.emplace_back(f * 1.1f - 2.0f, -f * f * 0.37f, 1e4f + f / 3.0f);
    if (normals) scan.normals.push_back(Eigen::Vector3f(1.0f, f - 2.0f, 0.25f).normalized());
    if (colors) {
      scan.colors.push_back({static_cast<std::uint8_t>(50 * i), 7, static_cast<std::uint8_t>(i)});
    }
  }
  scan.triangles = {{0, 1, 2}, {0, 2, 3}, {3, 2, 4}};
  return scan;
}

std::string write_off(const Scan& scan) {
  std::string out = scan.has_colors() ? "C" : "";
  out += scan.has_normals() ? "NOFF\n" : "OFF\n";
  out += "# comment line\n";
  out += num(scan.points.size()) + ' ' + num(scan.triangles.size()) + " 0\n";
  for (std::size_t i = 0; i < scan.points.size(); ++i) {
    const auto& p = scan.points[i];
    out += num(p.x()) + ' ' + num(p.y()) + ' ' + num(p.z());
    if (scan.has_normals()) {
      const auto& n = scan.normals[i];
      out += ' ' + num(n.x()) + ' ' + num(n.y()) + ' ' + num(n.z());
    }
    if (scan.has_colors()) {
      for (const std::uint8_t c : scan.colors[i]) out += ' ' + num(c);
      out += " 255";
    }
    out += "\n";
  }
  for (const Triangle& t : scan.triangles) {
    out += "3 " + num(t[0]) + ' ' + num(t[1]) + ' ' + num(t[2]) + "\n";
  }
  return out;
}

void expect_same(const Scan& a, const Scan& b) {
  EXPECT_EQ(a.points, b.points);
  EXPECT_EQ(a.normals, b.normals);
  EXPECT_EQ(a.colors, b.colors);
  EXPECT_EQ(a.triangles, b.triangles);
}

TEST(OffReader, RoundTripEveryVariant) {
  for (const bool normals : {false, true}) {
    for (const bool colors : {false, true}) {
      SCOPED_TRACE(std::to_string(normals) + std::to_string(colors));
      const Scan scan = sample_scan(normals, colors);
      expect_same(read_off(write_off(scan), "rt.off"), scan);
    }
  }
}

TEST(OffReader, CountsOnTheHeaderLineAndPolygons) {
  const Scan scan = read_off(
      "OFF 5 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n0.5 2 0\n4 0 1 2 3\n5 0 1 2 4 3 255 0 0\n", "h.off");
  EXPECT_EQ(scan.points.size(), 5u);
  EXPECT_EQ(scan.triangles,
            (std::vector<Triangle>{{0, 1, 2}, {0, 2, 3}, {0, 1, 2}, {0, 2, 4}, {0, 4, 3}}));
}

TEST(OffReader, CommentsBlankLinesAndTwoCounts) {
  const Scan scan =
      read_off("# lead\nOFF\r\n\n3 1\r\n0 0 0 # a\n\n1 0 0\n0 1 0\n3 0 1 2\n", "c.off");
  EXPECT_EQ(scan.points[1], Eigen::Vector3f(1, 0, 0));
  EXPECT_EQ(scan.triangles.size(), 1u);
}

TEST(OffReader, FloatColoursAndUnitNormals) {
  const Scan scan =
      read_off("CNOFF\n2 0 0\n0 0 0 0 0 2 1.0 0.5 0 1\n1 0 0 3 0 0 0 0.2 1\n", "f.off");
  EXPECT_EQ(scan.colors, (std::vector<Rgb>{{255, 128, 0}, {0, 51, 255}}));
  EXPECT_EQ(scan.normals, (std::vector<Eigen::Vector3f>{{0, 0, 1}, {1, 0, 0}}));
  EXPECT_TRUE(scan.triangles.empty());
  // A zero normal cannot be used: the scan gets none.
  EXPECT_FALSE(read_off("NOFF 1 0 0\n0 0 0 0 0 0\n", "z.off").has_normals());
}

struct BadInput {
  std::string text;
  std::string fragment;
};

TEST(OffReader, MalformedInputsAreRefusedWithAReason) {
  const std::string tri = "0.0000 0.0000 0.0000\n1.0000 0.0000 0.0000\n0.0000 1.0000 0.0000\n";
  const std::vector<BadInput> cases = {
      {"", "bad.off: empty file"},
      {"ply\nformat ascii 1.0\n", "line 1: expected an OFF header (OFF, COFF, NOFF or CNOFF)"},
      {"4OFF\n1 0 0\n0 0 0 1\n", "'4OFF' files are not supported"},
      {"nOFF\n4\n1 0 0\n0 0 0 0\n", "'nOFF' files are not supported"},
      {std::string("OFF BINARY\n\0\0\0\3", 15), "line 1: binary OFF is not supported"},
      {"OFF\n", "unexpected end of file, expected 'vertices faces edges'"},
      {"OFF\n3\n", "found 1 values"},
      {"OFF\n-3 1 0\n" + tri, "negative vertex or face count"},
      {"OFF\n0 0 0\n", "no vertices"},
      {"OFF\n1000000 0 0\n" + tri, "line 2: header claims 1000000 vertices but only 63 bytes"},
      {"OFF\n3 1000000000 0\n" + tri, "header claims 1000000000 faces"},
      {"OFF 4 0 0\n" + tri, "unexpected end of file: the header claims 4 vertices, found 3"},
      {"OFF\n3 3 0\n" + tri + "3 0 1 2\n", "the header claims 3 faces, found 1"},
      {"OFF\n3 1 0\n0 0 nan\n" + tri, "line 3: non-finite z coordinate 'nan'"},
      {"OFF\n3 1 0\n-inf 0 0\n" + tri, "non-finite x coordinate '-inf'"},
      {"OFF\n3 1 0\n" + tri + "3 0 1 3\n", "line 6: vertex index '3' out of range (3 vertices)"},
      {"OFF\n3 1 0\n" + tri + "3 0 -1 2\n", "vertex index '-1' out of range"},
      {"OFF\n3 1 0\n" + tri + "2 0 1\n", "face with 2 vertices (at least 3 needed)"},
      {"OFF\n3 1 0\n" + tri + "4 0 1 2\n", "face claims 4 vertices but lists 3 values"},
      {"OFF\n3 1 0\n" + tri + "3 0 1 2\n9 9 9\n", "line 7: unexpected data '9'"},
      {"OFF\n3 1 0\n0 0\n" + tri, "vertex 0: expected 3 values, found 2"},
      {"COFF\n3 0 0\n" + tri, "expected 3 values and 3 or 4 colour components"},
      {"COFF\n1 0 0\n0 0 0 300 0 0\n", "colour component '300' outside 0..255"},
      {"COFF\n1 0 0\n0 0 0 0.5 2.0 0\n", "colour component '2.0' outside 0..1"},
      {"OFF\n3 1 0\n" + tri + "3 0 1 2\x7f\n", "non-text byte 0x7f"},
  };
  for (const BadInput& c : cases) {
    SCOPED_TRACE(c.text);
    expect_error([&] { read_off(c.text, "bad.off"); }, ErrorKind::kParse, c.fragment);
  }
}

TEST(OffReader, ReadScanPicksTheReaderByExtension) {
  const auto dir = mpuface::testing::temp_dir("");
  const Scan scan = sample_scan(true, true);
  mpuface::testing::write_file(dir / "face.off", write_off(scan));
  expect_same(read_scan(dir / "face.off"), scan);
}

}  // namespace
}  // namespace mpuface::io
