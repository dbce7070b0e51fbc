#include <charconv>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "io/readers.hpp"
#include "mpuface/scan_io.hpp"
#include "test_util.hpp"

namespace mpuface::io {
namespace {

using mpuface::testing::expect_error;

std::string num(float value) {
  return mpuface::testing::shortest(value);
}

// A range image: X = column, Y = -row (rows grow downward), Z a gentle bump; `valid` per pixel.
struct Grid {
  int rows = 0;
  int cols = 0;
  std::vector<bool> valid;
  std::vector<Eigen::Vector3f> xyz;
};

Grid make_grid(int rows, int cols, const std::vector<int>& holes = {}) {
  Grid g{rows, cols, std::vector<bool>(rows * cols, true), {}};
  for (const int h : holes) g.valid[h] = false;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      g.xyz.emplace_back(0.71f * static_cast<float>(c) - 3.0f, -0.69f * static_cast<float>(r),
                         -1200.0f + 0.01f * static_cast<float>(r * c));
    }
  }
  return g;
}

// FRGC layout; `per_line` values a line (0: one line per block, as FRGC writes them).
std::string write_abs(const Grid& g, int per_line = 0) {
  std::string out = num(static_cast<float>(g.rows)) + " rows\n" + num(static_cast<float>(g.cols)) +
                    " columns\npixels (flag X Y Z):\n";
  std::vector<std::string> values;
  for (const bool v : g.valid) values.push_back(v ? "1" : "0");
  for (int axis = 0; axis < 3; ++axis) {
    for (std::size_t i = 0; i < g.xyz.size(); ++i) {
      values.push_back(g.valid[i] ? num(g.xyz[i][axis]) : "-999999.000000");
    }
  }
  const std::size_t n = g.xyz.size();
  for (std::size_t i = 0; i < values.size(); ++i) {
    out += values[i];
    const bool end_of_line = per_line == 0 ? (i + 1) % n == 0 : (i + 1) % per_line == 0;
    out += end_of_line ? "\n" : " ";
  }
  return out;
}

std::vector<Eigen::Vector3f> valid_points(const Grid& g) {
  std::vector<Eigen::Vector3f> out;
  for (std::size_t i = 0; i < g.xyz.size(); ++i) {
    if (g.valid[i]) out.push_back(g.xyz[i]);
  }
  return out;
}

void expect_faces_up(const Scan& scan) {
  for (const Triangle& t : scan.triangles) {
    const Eigen::Vector3f& a = scan.points[t[0]];
    const Eigen::Vector3f n = (scan.points[t[1]] - a).cross(scan.points[t[2]] - a);
    EXPECT_GT(n.z(), 0.0f) << t[0] << " " << t[1] << " " << t[2];
  }
}

TEST(AbsReader, RoundTripDropsInvalidPixels) {
  const Grid g = make_grid(4, 5, {0, 7, 19});
  const Scan scan = read_abs(write_abs(g), "rt.abs");
  EXPECT_EQ(scan.points, valid_points(g));
  EXPECT_FALSE(scan.has_normals());
  EXPECT_FALSE(scan.has_colors());
  expect_faces_up(scan);
}

TEST(AbsReader, AFullPlaneGivesTwoTrianglesACellFacingPlusZ) {
  const Grid g = make_grid(6, 7);
  const Scan scan = read_abs(write_abs(g), "plane.abs");
  EXPECT_EQ(scan.points.size(), 42u);
  EXPECT_EQ(scan.triangles.size(), 2u * 5u * 6u);
  expect_faces_up(scan);
  EXPECT_EQ(scan.triangles[0], (Triangle{0, 7, 1}));
  EXPECT_EQ(scan.triangles[1], (Triangle{1, 7, 8}));
}

TEST(AbsReader, CellsWithThreeValidPixelsGiveOneTriangle) {
  for (int hole = 0; hole < 4; ++hole) {
    const Grid g = make_grid(2, 2, {hole});
    const Scan scan = read_abs(write_abs(g), "cell.abs");
    ASSERT_EQ(scan.triangles.size(), 1u) << hole;
    expect_faces_up(scan);
  }
  const Scan two = read_abs(write_abs(make_grid(2, 2, {0, 3})), "two.abs");
  EXPECT_EQ(two.points.size(), 2u);
  EXPECT_TRUE(two.triangles.empty());
}

TEST(AbsReader, ValuesMayBeWrappedOnAnyLines) {
  const Grid g = make_grid(3, 4, {5});
  const Scan expected = read_abs(write_abs(g), "a.abs");
  for (const int per_line : {1, 5, 7, 1000}) {
    const Scan scan = read_abs(write_abs(g, per_line), "w.abs");
    EXPECT_EQ(scan.points, expected.points) << per_line;
    EXPECT_EQ(scan.triangles, expected.triangles) << per_line;
  }
  // No newline at the end, tabs and CRLF.
  const Scan tight =
      read_abs("1 rows\r\n1 columns\r\npixels (flag X Y Z):\r\n1\t2\r\n3 4", "t.abs");
  EXPECT_EQ(tight.points, (std::vector<Eigen::Vector3f>{{2, 3, 4}}));
}

struct BadInput {
  std::string text;
  std::string fragment;
};

TEST(AbsReader, MalformedInputsAreRefusedWithAReason) {
  const std::string h = "pixels (flag X Y Z):\n";
  const std::string one = "1 rows\n2 columns\n" + h;
  const std::vector<BadInput> cases = {
      {"", "bad.abs: unexpected end of file, expected the 'rows' header line"},
      {"480 rows\n", "expected the 'columns' header line"},
      {"1 rows\n2 columns\n", "expected the header line 'pixels (flag X Y Z):'"},
      {"1 rows\n2 cols\n" + h, "line 2: expected the header line 'N columns', found '2' 'cols'"},
      {"rows 1\n", "line 1: expected the header line 'N rows'"},
      {"0 rows\n2 columns\n" + h, "the number of rows must be positive"},
      {"1 rows\n-2 columns\n" + h, "the number of columns must be positive"},
      {"x rows\n", "expected rows (an integer), found 'x'"},
      {"3000000 rows\n2 columns\n" + h, "(3000000) is larger than the limit"},
      {"1000 rows\n1000 columns\n" + h + "1 1\n",
       "line 3: header claims 1000000 pixels but only 4 bytes follow"},
      {one + "1 2\n0 0 0 0 0 0\n", "flag '2' of pixel 1 is neither 0 nor 1"},
      {one + "1 1\n0.0 0.0\n0.0 0.0\n0 ", "unexpected end of file: expected 2 Z values, found 1"},
      {one + "1 1\n0.000 0.000\n0.000 0.000\n", "expected 2 Z values, found 0"},
      {one + "1 1\n0 nan\n0 0\n0 0\n", "line 5: non-finite or out of range X value 'nan'"},
      {one + "1 1\n0 0\n0 0\n0 -inf\n",
       "non-finite or out of range Z value '-inf' of valid pixel 1"},
      {one + "1 1\n0 0\n0 1e39\n0 0\n", "out of range Y value '1e39'"},
      {one + "1 1\n0 0\n0 y\n0 0\n", "expected the Y value of pixel 1, found 'y'"},
      {one + "0 0\n0 0\n0 0\n0 0\n", "no valid pixels"},
      {one + "1 1\n0 0\n0 0\n0 0\n0\n", "line 8: unexpected data '0' after the 2 Z values"},
      {one + "1 1\n0 0\n0\x1b 0\n0 0\n", "non-text byte 0x1b"},
  };
  for (const BadInput& c : cases) {
    SCOPED_TRACE(c.text);
    expect_error([&] { read_abs(c.text, "bad.abs"); }, ErrorKind::kParse, c.fragment);
  }
  // Coordinates of invalid pixels may be anything numeric.
  EXPECT_NO_THROW(read_abs(one + "1 0\n0 nan\n0 inf\n0 -999999\n", "ok.abs"));
}

TEST(AbsReader, ReadScanPicksTheReaderByExtension) {
  const auto dir = mpuface::testing::temp_dir("");
  const Grid g = make_grid(3, 3, {4});
  mpuface::testing::write_file(dir / "face.abs", write_abs(g));
  const Scan scan = read_scan(dir / "face.abs");
  EXPECT_EQ(scan.points, valid_points(g));
  EXPECT_EQ(scan.triangles.size(), 4u);
}

}  // namespace
}  // namespace mpuface::io
