#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "io/readers.hpp"
#include "mpuface/scan_io.hpp"
#include "test_util.hpp"

namespace mpuface::io {
namespace {

using mpuface::testing::expect_error;

const std::string kHeader = "#VRML V2.0 utf8\n";

std::string face_set(const std::string& points, const std::string& index,
                     const std::string& extra = "") {
  return "Shape { geometry IndexedFaceSet { coord Coordinate { point [ " + points +
         " ] } coordIndex [ " + index + " ] " + extra + " } }\n";
}

void expect_point(const Scan& s, std::size_t i, float x, float y, float z) {
  ASSERT_LT(i, s.points.size());
  EXPECT_NEAR(s.points[i].x(), x, 1e-5f) << "point " << i;
  EXPECT_NEAR(s.points[i].y(), y, 1e-5f) << "point " << i;
  EXPECT_NEAR(s.points[i].z(), z, 1e-5f) << "point " << i;
}

Scan awkward_scan() {
  Scan s;
  s.points = {{0.1f, -123.456f, 3.4e38f}, {1e-40f, -0.0f, 1.f / 3.f}, {7.f, 8.5f, -1e-7f}};
  s.triangles = {{0, 1, 2}, {2, 1, 0}};
  return s;
}

void expect_same(const Scan& a, const Scan& b) {
  ASSERT_EQ(a.points.size(), b.points.size());
  for (std::size_t i = 0; i < a.points.size(); ++i) EXPECT_EQ(a.points[i], b.points[i]) << i;
  ASSERT_EQ(a.normals.size(), b.normals.size());
  for (std::size_t i = 0; i < a.normals.size(); ++i) EXPECT_EQ(a.normals[i], b.normals[i]) << i;
  EXPECT_EQ(a.triangles, b.triangles);
  EXPECT_EQ(a.colors, b.colors);
}

TEST(VrmlIo, RoundTripTrianglesExactly) {
  const Scan s = awkward_scan();
  const std::string text = write_vrml(s);
  EXPECT_EQ(text.rfind("#VRML V2.0 utf8\n", 0), 0u);
  EXPECT_NE(text.find("solid FALSE"), std::string::npos);
  expect_same(read_vrml(text, "t.wrl"), s);
}

TEST(VrmlIo, RoundTripNormalsAndColoursExactly) {
  Scan s = awkward_scan();
  s.normals = {Eigen::Vector3f(1, 2, 3).normalized(), {0, 0, -1}, {0.6f, 0.8f, 0}};
  s.colors = {{0, 128, 255}, {1, 2, 3}, {254, 127, 77}};
  const std::string text = write_vrml(s);
  EXPECT_NE(text.find("normalPerVertex TRUE"), std::string::npos);
  expect_same(read_vrml(text, "t.wrl"), s);
}

TEST(VrmlIo, RoundTripPointSetExactly) {
  Scan s = awkward_scan();
  s.triangles.clear();
  s.colors = {{9, 8, 7}, {255, 0, 1}, {100, 200, 50}};
  std::string text = write_vrml(s);
  EXPECT_NE(text.find("PointSet"), std::string::npos);
  expect_same(read_vrml(text, "p.wrl"), s);
  s.normals = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  expect_same(read_vrml(write_vrml(s), "p.wrl"), s);
}

const std::string kGavab = kHeader + R"(
# Exported scan "cara" { not a node }
WorldInfo { title "cara { 1 } # no comment \"q\" ]" info [ "a", "b}" ] }
DEF Face Transform {
  translation 10 0 0
  rotation 0 0 1 1.5707963267948966
  scale 2 2 2
  children [
    DEF Inner Transform {
      translation 0 1 0
      children [
        Shape {
          appearance Appearance {
            material DEF Skin Material { diffuseColor 0.8 0.6 0.5 shininess 0.2 }
            texture ImageTexture { url "cara.bmp" repeatS FALSE }
          }
          geometry DEF cara-FACES IndexedFaceSet {
            ccw TRUE solid FALSE creaseAngle 0.5
            coord DEF cara-COORD Coordinate { point [
              0 0 0, 1 0 0, 1 1 0, 0 1 0,  # a quad
              2 0 0, 3 0 0, 3 1 0, 2.5 2 0, 2 1 0 ] }  # a pentagon
            texCoord TextureCoordinate { point [ 0 0, 1 0, 1 1, 0 1, 0 0, 1 0, 1 1, 0.5 1, 0 1 ] }
            coordIndex [ 0, 1, 2, 3, -1, 4 5 6 7 8 ]
            texCoordIndex [ 0 1 2 3 -1 4 5 6 7 8 -1 ]
          }
        }
      ]
    }
    Shape {
      appearance Appearance { material USE Skin }
      geometry IndexedFaceSet { coord Coordinate { point [ 0 0 1, 1 0 1, 0 1 1 ] }
                                coordIndex [ 0 1 2 -1 ] }
    }
  ]
}
)";

void check_gavab(const Scan& s) {
  ASSERT_EQ(s.points.size(), 12u);
  const std::vector<Triangle> want = {{0, 1, 2}, {0, 2, 3}, {4, 5, 6},
                                      {4, 6, 7}, {4, 7, 8}, {9, 10, 11}};
  EXPECT_EQ(s.triangles, want);
  EXPECT_FALSE(s.has_normals());
  // Inner: +y; outer: scale 2, rotate 90 degrees about z ((x, y) -> (-y, x)), +10 x.
  expect_point(s, 0, 8, 0, 0);
  expect_point(s, 1, 8, 2, 0);
  expect_point(s, 7, 4, 5, 0);
  expect_point(s, 9, 10, 0, 2);
  expect_point(s, 10, 10, 2, 2);
}

TEST(VrmlIo, GavabStyleFileWithNestedTransformsAndTwoShapes) {
  check_gavab(read_vrml(kGavab, "cara.wrl"));
}

TEST(VrmlIo, ReadsThroughReadScanAndWritesThroughWriteScan) {
  const auto dir = mpuface::testing::temp_dir("");
  mpuface::testing::write_file(dir / "cara.wrl", kGavab);
  const Scan s = read_scan(dir / "cara.wrl");
  check_gavab(s);
  write_scan(s, dir / "copy.wrl");
  expect_same(read_scan(dir / "copy.wrl"), s);
}

TEST(VrmlIo, CenterAndScaleOrientationFollowVrml97Order) {
  const std::string pts = "2 0 0, 0 1 0, 1 0 0";
  const Scan s = read_vrml(kHeader +
                               "Transform { center 1 0 0 rotation 0 0 1 1.5707963267948966 "
                               "children [" +
                               face_set(pts, "0 1 2") +
                               "] }\n"
                               "Transform { scale 2 1 1 scaleOrientation 0 0 1 1.5707963267948966 "
                               "children [" +
                               face_set(pts, "0 1 2") + "] }",
                           "c.wrl");
  expect_point(s, 0, 1, 1, 0);  // rotated about the centre (1, 0, 0)
  expect_point(s, 1, 0, -1, 0);
  expect_point(s, 3, 2, 0, 0);  // scale 2 along the rotated x axis, which is y
  expect_point(s, 4, 0, 2, 0);
  expect_point(s, 5, 1, 0, 0);
}

TEST(VrmlIo, NormalsUseTheInverseTransposeAndMirrorsFlipWinding) {
  const std::string normals = "normal Normal { vector [ 0.70710678 0.70710678 0, 0 0 1, 0 0 1 ] }";
  const Scan s = read_vrml(kHeader + "Transform { scale -1 2 1 children " +
                               face_set("0 0 0, 1 0 0, 0 1 0", "0 1 2 -1", normals) + "}",
                           "n.wrl");
  ASSERT_TRUE(s.has_normals());
  const Eigen::Vector3f want = Eigen::Vector3f(-1, 0.5f, 0).normalized();
  EXPECT_NEAR((s.normals[0] - want).norm(), 0, 1e-6f);
  EXPECT_EQ(s.triangles, (std::vector<Triangle>{{0, 2, 1}}));
  expect_point(s, 2, 0, 2, 0);
}

TEST(VrmlIo, CcwFalseFlipsWinding) {
  const Scan s =
      read_vrml(kHeader + face_set("0 0 0, 1 0 0, 1 1 0, 0 1 0", "0 1 2 3", "ccw FALSE"), "w.wrl");
  EXPECT_EQ(s.triangles, (std::vector<Triangle>{{0, 2, 1}, {0, 3, 2}}));
}

TEST(VrmlIo, PerFaceOrIndexedAttributesAreDropped) {
  const std::string pts = "0 0 0, 1 0 0, 0 1 0";
  const std::string n = "normal Normal { vector [ 0 0 1, 0 0 1, 0 0 1 ] } ";
  const std::string c = "color Color { color [ 1 0 0, 0 1 0, 0 0 1 ] } ";
  Scan s = read_vrml(kHeader + face_set(pts, "0 1 2 -1", n + c + "normalIndex [ 0 1 2 -1 ]"), "a");
  EXPECT_TRUE(s.has_normals());
  EXPECT_EQ(s.colors, (std::vector<Rgb>{{255, 0, 0}, {0, 255, 0}, {0, 0, 255}}));
  s = read_vrml(kHeader + face_set(pts, "0 1 2", n + c + "normalIndex [ 2 1 0 ] colorIndex [0]"),
                "b");
  EXPECT_FALSE(s.has_normals());
  EXPECT_FALSE(s.has_colors());
  s = read_vrml(
      kHeader + face_set(pts, "0 1 2", n + "normalPerVertex FALSE") + face_set(pts, "0 1 2", c),
      "c");
  EXPECT_FALSE(s.has_normals());
  EXPECT_FALSE(s.has_colors());  // the first shape has none
  EXPECT_EQ(s.points.size(), 6u);
}

TEST(VrmlIo, SwitchUseProtoRouteAndScriptAreHandled) {
  const std::string text = kHeader + R"(
PROTO Thing [ field SFVec3f p 0 0 0 ] { Group { children [ Shape { } ] } }
EXTERNPROTO Far [ field SFInt32 n ] [ "far.wrl", "http://x/far.wrl" ]
DEF S Script { field SFFloat f 1.5 eventIn SFBool go url "javascript: a { b }" }
ROUTE S.f TO T.translation
Thing { p 1 2 3 }
Switch { whichChoice 1 choice [
  Shape { geometry PointSet { coord Coordinate { point [ 5 5 5 ] } } }
  Shape { geometry IndexedFaceSet { coord DEF C Coordinate { point [ 0 0 0, 1 0 0, 0 1 0 ] }
                                    coordIndex [ 0 1 2 ] } }
] }
Transform { translation 0 0 1 children Shape { geometry IndexedFaceSet { coord USE C
                                                                         coordIndex [ 2 1 0 ] } } }
)";
  const Scan s = read_vrml(text, "s.wrl");
  ASSERT_EQ(s.points.size(), 6u);
  EXPECT_EQ(s.triangles, (std::vector<Triangle>{{0, 1, 2}, {5, 4, 3}}));
  expect_point(s, 5, 0, 1, 1);
}

TEST(VrmlIo, UseCannotBlowUpOrRecurse) {
  std::string wide =
      kHeader + "DEF A0 Group { children [" + face_set("0 0 0, 1 0 0, 0 1 0", "0 1 2") + "] }\n";
  std::string deep =
      kHeader + "DEF B0 Group { children [" + face_set("0 0 0, 1 0 0, 0 1 0", "0 1 2") + "] }\n";
  for (int i = 0; i < 60; ++i) {
    const std::string a = std::to_string(i), b = std::to_string(i + 1);
    wide += "DEF A" + b + " Group { children [ USE A" + a + " USE A" + a + " ] }\n";
  }
  for (int i = 0; i < 150; ++i) {
    deep +=
        "DEF B" + std::to_string(i + 1) + " Group { children USE B" + std::to_string(i) + " }\n";
  }
  expect_error([&] { read_vrml(wide, "w.wrl"); }, ErrorKind::kParse, "USE repeats more geometry");
  expect_error([&] { read_vrml(deep, "d.wrl"); }, ErrorKind::kParse, "deeper than 100 levels");
}

TEST(VrmlIo, AcceptsHeaderVariants) {
  const std::string body = face_set("0 0 0, 1 0 0, 0 1 0", "0 1 2");
  for (const std::string header :
       {"#VRML V2.0 utf8\r\n", "#VRML V2.0\n", "\xEF\xBB\xBF#VRML V2.0 utf8 x\n"}) {
    EXPECT_EQ(read_vrml(header + body, "h.wrl").triangles.size(), 1u) << header;
  }
}

TEST(VrmlIo, MalformedInputsGiveClearErrors) {
  const std::string tri = "0 0 0, 1 0 0, 0 1 0";
  std::string deep;
  for (int i = 0; i < 150; ++i) deep += "Group { children [ ";
  const struct {
    std::string text;
    std::string fragment;
  } cases[] = {
      {"#VRML V1.0 ascii\nSeparator { }\n", "line 1: VRML 1.0 is not supported"},
      {"#X3D V3.0 utf8\n", "line 1: not a VRML 2.0 file"},
      {"", "empty file"},
      {" \n\n", "empty file"},
      {kHeader + "Shape { geometry IndexedFaceSet { coord Coordinate {\n point [ 0 0 0",
       "unterminated '['"},
      {kHeader + "Group { }\n}", "line 3: expected a node, found '}'"},
      {kHeader + "Group { children [ Shape { ] }", "found ']'"},
      {kHeader + "Group {", "unterminated '{' opened at line 2"},
      {kHeader + face_set("0 0 nan", "0"), "non-finite number 'nan'"},
      {kHeader + face_set("0 0 -inf", "0"), "non-finite number '-inf'"},
      {kHeader + face_set("0 0 1e39", "0"), "out of float range"},
      {kHeader + "\n\n" + face_set(tri, "0 1 2 -1\n 0 3 1"),
       "b.wrl: line 5: coordIndex 3 is out of range"},
      {kHeader + face_set(tri, "0 1 -2"), "coordIndex -2 is out of range"},
      {kHeader + "WorldInfo { info [ \"two\nlines {\" ] }\n" + face_set(tri, "0 1 5"),
       "b.wrl: line 4: coordIndex 5 is out of range"},
      {kHeader + face_set("0 0 abc", "0"), "expected a number in Coordinate point, found 'abc'"},
      {kHeader + face_set("0 0 0 1", "0"), "has 4 numbers, not a multiple of 3"},
      {kHeader + deep, "nested deeper than 100 levels"},
      {kHeader + "Group { children [ Shape { geometry Box { size 1 1 1 } } ] }",
       "no IndexedFaceSet or PointSet with points"},
      {kHeader + "Group {\x01}", "non-text byte 0x01"},
      {kHeader + "WorldInfo { title \"open }\n", "line 2: unterminated string"},
      {kHeader + "Shape { geometry USE Missing }", "USE of undefined name 'Missing'"},
      {kHeader + face_set(tri, "0 1 2", "ccw MAYBE"), "expected TRUE or FALSE for ccw"},
      {kHeader + "PROTO P [ field SFInt32 x 1 } { }", "mismatched '}'"},
      {kHeader + "ROUTE a.b FROM c.d", "expected 'TO'"},
      {kHeader + "Transform { translation 1 2 }", "expected a number in translation, found '}'"},
      {kHeader + "Shape { geometry IndexedFaceSet { coordIndex [ 0 x ] } }",
       "expected an integer in coordIndex"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.text.substr(0, 80));
    expect_error([&] { read_vrml(c.text, "b.wrl"); }, ErrorKind::kParse, c.fragment);
  }
}

}  // namespace
}  // namespace mpuface::io
