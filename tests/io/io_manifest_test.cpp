#include "mpuface/manifest.hpp"

#include "test_util.hpp"

namespace mpuface {
namespace {

using mpuface::testing::expect_error;

Manifest sample() {
  Manifest m;
  m.expression_names = {"smile", "open_mouth"};
  m.landmark_names = {"nose_tip", "chin"};
  ManifestEntry e;
  e.subject = "cara1";
  e.role = "gallery";
  e.category = "frontal1";
  e.path = "cara1_frontal1.wrl";
  e.yaw_deg = 1.25f;
  e.pitch_deg = -35.5f;
  e.roll_deg = 0.1f;
  e.points = 41234;
  e.expression = {{"smile", 0.75f}, {"open_mouth", 0.0f}};
  e.landmarks = {{"nose_tip", Eigen::Vector3f(0.1f, -2.0f, 3.3f)}, {"chin", std::nullopt}};
  m.entries.push_back(e);
  return m;
}

TEST(Manifest, RoundTripKeepsEveryField) {
  const Manifest m = sample();
  const Manifest back = parse_manifest(format_manifest(m), "m.csv");
  ASSERT_EQ(back.entries.size(), 1u);
  const ManifestEntry& e = back.entries[0];
  EXPECT_EQ(back.expression_names, m.expression_names);
  EXPECT_EQ(back.landmark_names, m.landmark_names);
  EXPECT_EQ(e.subject, "cara1");
  EXPECT_EQ(e.role, "gallery");
  EXPECT_EQ(e.path, "cara1_frontal1.wrl");
  EXPECT_EQ(e.pitch_deg, -35.5f);
  EXPECT_EQ(e.points, 41234u);
  EXPECT_EQ(e.expression.at("smile"), 0.75f);
  ASSERT_TRUE(e.landmarks.at("nose_tip").has_value());
  EXPECT_EQ(*e.landmarks.at("nose_tip"), Eigen::Vector3f(0.1f, -2.0f, 3.3f));
  EXPECT_FALSE(e.landmarks.at("chin").has_value());
}

TEST(Manifest, MinimalColumnsAreEnough) {
  const Manifest m = parse_manifest("path,subject,category,role\na.ply,s1,frontal1,gallery\n", "m");
  ASSERT_EQ(m.entries.size(), 1u);
  EXPECT_EQ(m.entries[0].subject, "s1");
  EXPECT_TRUE(m.landmark_names.empty());
}

TEST(Manifest, MalformedRowsNameLineAndColumn) {
  const std::string header = format_manifest(Manifest{{}, {"nose_tip"}, {}});
  struct Case {
    std::string text, fragment;
  } cases[] = {
      {"", "empty manifest"},
      {"subject,role,category\n", "missing column 'path'"},
      {"subject,subject,role,category,path\n", "duplicate column 'subject'"},
      {header + "s,probe,frontal1,p.ply,0,0,0,1,1,2\n", "line 2: 10 cells, the header has 11"},
      {header + "s,probe,frontal1,p.ply,x,0,0,1,1,2,3\n", "column 'yaw': expected a number"},
      {header + "s,probe,frontal1,p.ply,0,0,0,1,1,,3\n", "landmark 'nose_tip' is partly missing"},
      {header + "s,probe,frontal1,p.ply,0,0,0,-4,1,2,3\n", "column 'points': bad count"},
      {header + "s,probe,frontal1,p.ply,nan,0,0,1,1,2,3\n", "column 'yaw'"},
      {header + ",probe,frontal1,p.ply,0,0,0,1,1,2,3\n", "empty subject or path"},
      {std::string("subject,role,category,path\n\x01\n"), "non-text byte"},
  };
  for (const Case& c : cases) {
    expect_error([&] { parse_manifest(c.text, "bad.csv"); }, ErrorKind::kParse, c.fragment);
  }
}

TEST(Manifest, WriterRefusesCellsThatWouldBreakTheCsv) {
  Manifest m = sample();
  m.entries[0].path = "a,b.ply";
  expect_error([&] { format_manifest(m); }, ErrorKind::kUsage, "contains a comma");
}

}  // namespace
}  // namespace mpuface
