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

// A small mesh with awkward coordinates, unit normals and colours.
Scan sample_scan() {
  Scan scan;
  for (int i = 0; i < 6; ++i) {
    scan.points.emplace_back(0.1f * static_cast<float>(i) - 3.7f, 1e-3f * static_cast<float>(i),
                             123.456f + static_cast<float>(i * i) / 7.0f);
    scan.normals.push_back(
        Eigen::Vector3f(static_cast<float>(i) - 2.5f, 1.0f, 0.3f * static_cast<float>(i))
            .normalized());
    scan.colors.push_back({static_cast<std::uint8_t>(40 * i), static_cast<std::uint8_t>(255 - i),
                           static_cast<std::uint8_t>(i * i)});
  }
  scan.triangles = {{0, 1, 2}, {2, 1, 3}, {3, 4, 5}, {5, 0, 3}};
  return scan;
}

std::string write_obj(const Scan& scan) {
  std::string out = "# written by the test\nmtllib x.mtl\no face\n";
  for (std::size_t i = 0; i < scan.points.size(); ++i) {
    const auto& p = scan.points[i];
    out += "v " + num(p.x()) + ' ' + num(p.y()) + ' ' + num(p.z());
    if (scan.has_colors()) {
      for (const std::uint8_t c : scan.colors[i]) out += ' ' + num(c / 255.0);
    }
    out += "\n";
  }
  for (const auto& n : scan.normals) {
    out += "vn " + num(n.x()) + ' ' + num(n.y()) + ' ' + num(n.z()) + "\n";
  }
  for (const Triangle& t : scan.triangles) {
    out += "f";
    for (const std::uint32_t v : t) {
      out += ' ' + num(v + 1);
      if (scan.has_normals()) out.append("//").append(num(v + 1));
    }
    out += "\n";
  }
  return out;
}

void expect_same(const Scan& a, const Scan& b) {
  EXPECT_EQ(a.points, b.points);
  EXPECT_EQ(a.normals, b.normals);
  EXPECT_EQ(a.colors, b.colors);
  EXPECT_EQ(a.triangles, b.triangles);
}

const std::string kQuad = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n";

TEST(ObjReader, RoundTripWithNormalsAndColours) {
  const Scan scan = sample_scan();
  expect_same(read_obj(write_obj(scan), "rt.obj"), scan);
}

TEST(ObjReader, RoundTripBareMesh) {
  Scan scan = sample_scan();
  scan.normals.clear();
  scan.colors.clear();
  expect_same(read_obj(write_obj(scan), "rt.obj"), scan);
}

TEST(ObjReader, AllSlashFormsGiveTheSameTriangles) {
  const std::vector<Triangle> expected = {{0, 1, 2}, {0, 2, 3}};
  const std::string vtvn = "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvn 0 0 1\n";
  for (const std::string face :
       {"f 1 2 3 4", "f 1/1 2/2 3/3 4/4", "f 1/1/1 2/2/1 3/3/1 4/4/1", "f 1//1 2//1 3//1 4//1",
        "f -4 -3 -2 -1", "f -4/-4/-1 2/-3 3 -1"}) {
    const Scan scan = read_obj(kQuad + vtvn + face + "\n", "q.obj");
    EXPECT_EQ(scan.triangles, expected) << face;
  }
}

TEST(ObjReader, NegativeIndicesAreRelativeToTheVerticesSoFar) {
  const Scan scan = read_obj(kQuad + "f -3 -2 -1\nv 5 5 5\nf -1 -2 -5\n", "n.obj");
  EXPECT_EQ(scan.triangles, (std::vector<Triangle>{{1, 2, 3}, {4, 3, 0}}));
}

TEST(ObjReader, PolygonsAreFanTriangulated) {
  const Scan scan = read_obj(kQuad + "v 0.5 2 0\nf 1 2 3 5 4\n", "p.obj");
  EXPECT_EQ(scan.triangles, (std::vector<Triangle>{{0, 1, 2}, {0, 2, 4}, {0, 4, 3}}));
}

TEST(ObjReader, OtherKeywordsAndCommentsAreIgnored) {
  const std::string text =
      "# comment\r\nmtllib a.mtl\no obj\ng group\ns 1\nusemtl skin\nv 0 0 0 # trailing\n"
      "v 1 0 0 1.0\nv 0 1 0\nvp 0.5\nl 1 2\np 3\ncstype bezier\nf 1 2 3\n\n";
  const Scan scan = read_obj(text, "k.obj");
  EXPECT_EQ(scan.points.size(), 3u);
  EXPECT_EQ(scan.triangles, (std::vector<Triangle>{{0, 1, 2}}));
  EXPECT_FALSE(scan.has_normals());
  EXPECT_FALSE(scan.has_colors());
}

TEST(ObjReader, LinesContinueAfterABackslash) {
  const Scan scan = read_obj("v 0 0 \\\n 0\nv 1 0 0\nv 0 1 0\nf 1 \\  \n2 \\\n3\n", "c.obj");
  EXPECT_EQ(scan.points[0], Eigen::Vector3f(0, 0, 0));
  EXPECT_EQ(scan.triangles, (std::vector<Triangle>{{0, 1, 2}}));
  expect_error([] { read_obj("v 0 0 \\\n0\nv 1 \\\n0 x\n", "c.obj"); }, ErrorKind::kParse,
               "c.obj: line 3: expected z coordinate");
}

TEST(ObjReader, VertexColoursWithWeight) {
  const Scan scan = read_obj("v 1 2 3 1 1 0.5 0\nv 4 5 6 0.5 0 0 1\n", "w.obj");
  EXPECT_EQ(scan.points[1], Eigen::Vector3f(4, 5, 6));
  EXPECT_EQ(scan.colors, (std::vector<Rgb>{{255, 128, 0}, {0, 0, 255}}));
}

TEST(ObjReader, NormalsFollowTheCornerRules) {
  // One normal a vertex and no face reference: the list is per vertex.
  Scan scan = read_obj(kQuad + "vn 0 0 1\nvn 0 0 1\nvn 0 0 2\nvn 0 0 1\nf 1 2 3\n", "a.obj");
  ASSERT_EQ(scan.normals.size(), 4u);
  EXPECT_EQ(scan.normals[2], Eigen::Vector3f(0, 0, 1));
  // Different normals on the corners of one vertex: averaged.
  scan = read_obj(kQuad + "vn 1 0 0\nvn 0 1 0\nf 1//1 2//1 3//1\nf 1//2 3//2 4//2\n", "b.obj");
  ASSERT_EQ(scan.normals.size(), 4u);
  EXPECT_NEAR(scan.normals[0].x(), 0.70710678f, 1e-6f);
  EXPECT_NEAR(scan.normals[0].y(), 0.70710678f, 1e-6f);
  EXPECT_EQ(scan.normals[1], Eigen::Vector3f(1, 0, 0));
  EXPECT_EQ(scan.normals[3], Eigen::Vector3f(0, 1, 0));
  // Equal vectors under different indices count as one normal.
  scan = read_obj(kQuad + "vn 0 0 1\nvn 0 0 1\nf 1//1 2//1 3//1\nf 1//2 3//2 4//2\n", "c.obj");
  ASSERT_EQ(scan.normals.size(), 4u);
  EXPECT_EQ(scan.normals[0], Eigen::Vector3f(0, 0, 1));
  // A vertex without a normal: none at all.
  scan = read_obj(kQuad + "vn 0 0 1\nf 1//1 2//1 3//1\nf 1 3 4\n", "d.obj");
  EXPECT_FALSE(scan.has_normals());
  // Fewer normals than vertices and no reference: none.
  scan = read_obj(kQuad + "vn 0 0 1\nf 1 2 3\n", "e.obj");
  EXPECT_FALSE(scan.has_normals());
  // Opposite normals cancel: none rather than a zero vector.
  scan =
      read_obj(kQuad + "vn 0 0 1\nvn 0 0 -1\nf 1//1 2//1 3//1 4//1\nf 1//2 4//1 3//1\n", "f.obj");
  EXPECT_FALSE(scan.has_normals());
}

struct BadInput {
  std::string text;
  std::string fragment;
};

TEST(ObjReader, MalformedInputsAreRefusedWithAReason) {
  const std::string tri = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
  const std::vector<BadInput> cases = {
      {"", "bad.obj: no vertices"},
      {"# just a comment\n\n", "no vertices"},
      {"f 1 2 3\n", "line 1: vertex index '1' out of range (0 defined so far)"},
      {"v 1 2\n", "line 1: vertex needs 'x y z [w] [r g b]', found 2 values"},
      {"v 1 2 3 4 5\n", "found 5 values"},
      {tri + "v 1 2 nan\n", "line 4: non-finite z coordinate 'nan'"},
      {tri + "v inf 2 3\n", "non-finite x coordinate 'inf'"},
      {tri + "v 1e39 2 3\n", "out of float range"},
      {tri + "v 1 2 3z\n", "expected z coordinate, found '3z'"},
      {tri + "f 0 1 2\n", "line 4: vertex index 0 (OBJ indices start at 1)"},
      {tri + "f 1 2 4\n", "line 4: vertex index '4' out of range (3 defined so far)"},
      {tri + "f -4 1 2\n", "vertex index '-4' out of range"},
      {tri + "f 1 2 x\n", "expected vertex index (an integer), found 'x'"},
      {tri + "f 1 2\n", "face with 2 vertices (at least 3 needed)"},
      {tri + "vn 0 0 1\nf 1//2 2//1 3//1\n", "line 5: normal index '2' out of range"},
      {tri + "f 1/1 2 3\n", "texture index '1' out of range"},
      {tri + "f 1/1/1/1 2 3\n", "has more than 3 parts"},
      {tri + "vn 0 1\n", "normal needs 'vn x y z'"},
      {tri + "v 0 0 1 1 0 0\n", "vertex has a colour but the first vertex has none"},
      {"v 0 0 0 1 1 1\nv 1 0 0\n", "line 2: vertex has no colour but the first vertex has one"},
      {"v 0 0 0 1 2 1\n", "colour component '2' outside 0..1"},
      {tri + "f 1 2 3\x01\n", "byte 31 (line 4): non-text byte 0x01"},
      {std::string("v 0 0 0\0", 8), "non-text byte 0x00"},
  };
  for (const BadInput& c : cases) {
    SCOPED_TRACE(c.text);
    expect_error([&] { read_obj(c.text, "bad.obj"); }, ErrorKind::kParse, c.fragment);
  }
}

TEST(ObjReader, ReadScanPicksTheReaderByExtension) {
  const auto dir = mpuface::testing::temp_dir("");
  const Scan scan = sample_scan();
  mpuface::testing::write_file(dir / "face.obj", write_obj(scan));
  expect_same(read_scan(dir / "face.obj"), scan);
}

}  // namespace
}  // namespace mpuface::io
