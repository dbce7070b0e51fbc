#include <charconv>
#include <string>
#include <vector>

#include "io/readers.hpp"
#include "mpuface/scan_io.hpp"
#include "test_util.hpp"

namespace mpuface::io {
namespace {

using mpuface::testing::expect_error;

std::string num(float value) {
  return mpuface::testing::shortest(value);
}

Scan sample_scan(bool normals) {
  Scan scan;
  for (int i = 0; i < 7; ++i) {
    const auto f = static_cast<float>(i);
    scan.points.emplace_back(f / 3.0f - 1.0f, 2.5e-7f * f, -987.654f + f * f);
    if (normals) scan.normals.push_back(Eigen::Vector3f(f, 1.0f - f, 0.5f).normalized());
  }
  return scan;
}

std::string write_xyz(const Scan& scan, const std::string& sep) {
  std::string out = "# x y z" + std::string(scan.has_normals() ? " nx ny nz" : "") + "\n";
  for (std::size_t i = 0; i < scan.points.size(); ++i) {
    const auto& p = scan.points[i];
    out += num(p.x()) + sep + num(p.y()) + sep + num(p.z());
    if (scan.has_normals()) {
      const auto& n = scan.normals[i];
      out += sep + num(n.x()) + sep + num(n.y()) + sep + num(n.z());
    }
    out += "\n";
  }
  return out;
}

TEST(XyzReader, RoundTripWithEverySeparator) {
  for (const bool normals : {false, true}) {
    for (const std::string sep : {" ", "\t", ",", ";", ", ", " ; "}) {
      SCOPED_TRACE(sep + (normals ? " normals" : ""));
      const Scan scan = sample_scan(normals);
      const Scan back = read_xyz(write_xyz(scan, sep), "rt.xyz");
      EXPECT_EQ(back.points, scan.points);
      EXPECT_EQ(back.normals, scan.normals);
      EXPECT_TRUE(back.triangles.empty());
      EXPECT_FALSE(back.has_colors());
    }
  }
}

TEST(XyzReader, CommentsBlankLinesAndCrLf) {
  const Scan scan = read_xyz("\n# head\r\n1 2 3\r\n\r\n  4\t5 6 # tail\n\n# end", "c.xyz");
  EXPECT_EQ(scan.points, (std::vector<Eigen::Vector3f>{{1, 2, 3}, {4, 5, 6}}));
}

TEST(XyzReader, ExtraColumnsAreIgnored) {
  Scan scan = read_xyz("1 2 3 0.5\n4 5 6 0.7\n", "i.xyz");  // intensity
  EXPECT_EQ(scan.points.size(), 2u);
  EXPECT_FALSE(scan.has_normals());
  scan = read_xyz("1,2,3,0,0,2,255,0,0\n4,5,6,3,0,0,0,255,0\n", "c.xyz");
  EXPECT_EQ(scan.points[1], Eigen::Vector3f(4, 5, 6));
  EXPECT_EQ(scan.normals, (std::vector<Eigen::Vector3f>{{0, 0, 1}, {1, 0, 0}}));
  // A zero normal cannot be used: the scan gets none.
  EXPECT_FALSE(read_xyz("1 2 3 0 0 0\n", "z.xyz").has_normals());
}

struct BadInput {
  std::string text;
  std::string fragment;
};

TEST(XyzReader, MalformedInputsAreRefusedWithAReason) {
  const std::vector<BadInput> cases = {
      {"", "bad.xyz: no points"},
      {"# only comments\n\n  \n", "no points"},
      {"1 2\n", "line 1: expected at least 3 columns (x y z), found 2"},
      {"1 2 3\n4 5\n", "line 2: expected 3 columns like the first point (line 1), found 2"},
      {"# c\n1 2 3 4 5 6\n1 2 3\n", "line 3: expected 6 columns like the first point (line 2)"},
      {"1 2 3\n4 5 6 7\n", "found 4"},
      {"1 2 3\nnan 5 6\n", "line 2: non-finite x coordinate 'nan'"},
      {"1 2 inf\n", "non-finite z coordinate 'inf'"},
      {"1 2 3 0 0 NaN\n", "non-finite normal z"},
      {"1 2 3e40\n", "out of float range"},
      {"X Y Z\n1 2 3\n", "line 1: expected x coordinate, found 'X'"},
      {"1 2 3\n4 5 6x\n", "expected z coordinate, found '6x'"},
      {"1 2 3\n4 5\x02 6\n", "byte 9 (line 2): non-text byte 0x02"},
  };
  for (const BadInput& c : cases) {
    SCOPED_TRACE(c.text);
    expect_error([&] { read_xyz(c.text, "bad.xyz"); }, ErrorKind::kParse, c.fragment);
  }
}

TEST(XyzReader, ReadScanPicksTheReaderByExtension) {
  const auto dir = mpuface::testing::temp_dir("");
  const Scan scan = sample_scan(true);
  mpuface::testing::write_file(dir / "face.xyz", write_xyz(scan, " "));
  const Scan back = read_scan(dir / "face.xyz");
  EXPECT_EQ(back.points, scan.points);
  EXPECT_EQ(back.normals, scan.normals);
}

}  // namespace
}  // namespace mpuface::io
