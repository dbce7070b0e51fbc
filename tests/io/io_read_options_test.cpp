// ScanReadOptions: the option texts and their mapping of points and normals (scan_options.hpp).
#include <string>

#include "mpuface/scan_io.hpp"
#include "test_util.hpp"

namespace mpuface {
namespace {

using mpuface::testing::expect_error;

TEST(ReadOptions, ParsesIntrinsics) {
  const CameraIntrinsics k = parse_intrinsics("525,520.5, 319.5 ,239.5");
  EXPECT_EQ(k.fx, 525.0);
  EXPECT_EQ(k.fy, 520.5);
  EXPECT_EQ(k.cx, 319.5);
  EXPECT_EQ(k.cy, 239.5);
  EXPECT_EQ(k.scale, 1.0);
  EXPECT_EQ(parse_intrinsics("500,500,0,0,0.2").scale, 0.2);
  EXPECT_EQ(parse_intrinsics("5e2,+5e2,1,1").fy, 500.0);
}

TEST(ReadOptions, RefusesBadIntrinsics) {
  const auto refused = [](const std::string& text, const std::string& fragment) {
    SCOPED_TRACE(text);
    expect_error([&] { parse_intrinsics(text); }, ErrorKind::kUsage, fragment);
  };
  refused("525,525,319.5", "intrinsics '525,525,319.5': 3 values (expected fx,fy,cx,cy[,scale]");
  refused("1,2,3,4,5,6", "6 values");
  refused("", "1 values");
  refused("525,,319.5,239.5", "fy '' is not a number");
  refused("525,abc,319.5,239.5", "fy 'abc' is not a number");
  refused("525,525,319.5,239.5,x", "scale 'x' is not a number");
  refused("0,525,319.5,239.5", "fx must be positive");
  refused("-525,525,319.5,239.5", "fx must be positive");
  refused("525,525,-1,239.5", "cx must be non-negative");
  refused("525,525,319.5,239.5,0", "scale must be positive");
  refused("inf,525,319.5,239.5", "fx must be finite");
  refused("525,nan,319.5,239.5", "fy must be finite");
  refused("525,1e999,1,1", "fy '1e999' is not a number");
  refused("525 525 319.5 239.5", "1 values");
}

TEST(ReadOptions, ParsesUnitsAndUpAxes) {
  EXPECT_EQ(parse_length_unit("mm"), LengthUnit::kMillimetre);
  EXPECT_EQ(parse_length_unit("cm"), LengthUnit::kCentimetre);
  EXPECT_EQ(parse_length_unit("m"), LengthUnit::kMetre);
  EXPECT_EQ(parse_up_axis("y"), UpAxis::kY);
  EXPECT_EQ(parse_up_axis("+y"), UpAxis::kY);
  EXPECT_EQ(parse_up_axis("z"), UpAxis::kZ);
  EXPECT_EQ(parse_up_axis("+z"), UpAxis::kZ);
  EXPECT_EQ(parse_up_axis("-y"), UpAxis::kNegY);
  EXPECT_EQ(parse_up_axis("-z"), UpAxis::kNegZ);
  for (const UpAxis a : {UpAxis::kY, UpAxis::kZ, UpAxis::kNegY, UpAxis::kNegZ}) {
    EXPECT_EQ(parse_up_axis(up_axis_name(a)), a);
  }
  for (const LengthUnit u :
       {LengthUnit::kMillimetre, LengthUnit::kCentimetre, LengthUnit::kMetre}) {
    EXPECT_EQ(parse_length_unit(length_unit_name(u)), u);
  }
  expect_error([] { parse_length_unit("inch"); }, ErrorKind::kUsage,
               "units 'inch' is not a length unit: mm, cm or m");
  expect_error([] { parse_length_unit("MM"); }, ErrorKind::kUsage, "units 'MM'");
  expect_error([] { parse_up_axis("x"); }, ErrorKind::kUsage,
               "up axis 'x' is not supported: y, z, -y or -z");
  expect_error([] { parse_up_axis(""); }, ErrorKind::kUsage, "up axis ''");
}

// One point (1, 2, 3) with the normal (0, 0.6, 0.8), as an XYZ file.
constexpr const char* kXyz = "1 2 3 0 0.6 0.8\n";

Scan read_with(LengthUnit units, UpAxis up) {
  ScanReadOptions options;
  options.units = units;
  options.up_axis = up;
  return parse_scan(kXyz, ScanFormat::kXyz, "o.xyz", options);
}

TEST(ReadOptions, UnitsScalePointsNotNormals) {
  const Scan cm = read_with(LengthUnit::kCentimetre, UpAxis::kY);
  EXPECT_EQ(cm.points[0], Eigen::Vector3f(10, 20, 30));
  const Scan m = read_with(LengthUnit::kMetre, UpAxis::kY);
  EXPECT_EQ(m.points[0], Eigen::Vector3f(1000, 2000, 3000));
  EXPECT_EQ(m.normals[0], Eigen::Vector3f(0, 0.6f, 0.8f));
  EXPECT_EQ(parse_scan(kXyz, ScanFormat::kXyz, "o.xyz").points[0], Eigen::Vector3f(1, 2, 3));
}

TEST(ReadOptions, UpAxesTurnPointsAndNormals) {
  // Z up, face along -y (Blender): (x, y, z) -> (x, z, -y).
  const Scan z = read_with(LengthUnit::kMillimetre, UpAxis::kZ);
  EXPECT_EQ(z.points[0], Eigen::Vector3f(1, 3, -2));
  EXPECT_EQ(z.normals[0], Eigen::Vector3f(0, 0.8f, -0.6f));
  // Y down, face along -z (a camera's optical frame): (x, y, z) -> (x, -y, -z).
  const Scan neg_y = read_with(LengthUnit::kMillimetre, UpAxis::kNegY);
  EXPECT_EQ(neg_y.points[0], Eigen::Vector3f(1, -2, -3));
  EXPECT_EQ(neg_y.normals[0], Eigen::Vector3f(0, -0.6f, -0.8f));
  // Z down, face along +y: (x, y, z) -> (x, -z, y).
  const Scan neg_z = read_with(LengthUnit::kMetre, UpAxis::kNegZ);
  EXPECT_EQ(neg_z.points[0], Eigen::Vector3f(1000, -3000, 2000));
  EXPECT_EQ(neg_z.normals[0], Eigen::Vector3f(0, -0.8f, 0.6f));
}

TEST(ReadOptions, FaceLookingAlongMinusYInAZUpFileEndsUpLookingAlongPlusZ) {
  // A nose tip ahead of the face along -y (Blender's front view looks along +y at it).
  ScanReadOptions options;
  options.up_axis = UpAxis::kZ;
  const Scan s = parse_scan("0 0 0\n0 -20 0\n0 0 50\n", ScanFormat::kXyz, "f.xyz", options);
  EXPECT_GT(s.points[1].z(), s.points[0].z());  // the nose is the largest z
  EXPECT_GT(s.points[2].y(), s.points[0].y());  // the top of the head is up
}

TEST(ReadOptions, MetresThatOverflowFloatAreAParseError) {
  ScanReadOptions options;
  options.units = LengthUnit::kMetre;
  expect_error([&] { parse_scan("1e37 0 0\n", ScanFormat::kXyz, "big.xyz", options); },
               ErrorKind::kParse, "big.xyz: point 0 has a non-finite coordinate");
}

}  // namespace
}  // namespace mpuface
