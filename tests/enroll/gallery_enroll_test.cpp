// Enrollment end to end on synthetic scans: a template that samples like the surface, and clear
// rejections of scans that are not faces.
#include "bake/bake.hpp"
#include "enroll/enroll.hpp"
#include "store/gallery_store.hpp"
#include "synth/capture.hpp"
#include "test_util.hpp"

namespace mpuface {
namespace {

using mpuface::testing::expect_error;

const Scan& face_scan() {
  static const Scan scan = [] {
    const synth::FaceModel model = synth::subdivide(synth::builtin_face_model());
    return synth::capture_scan(model, synth::make_preset("gavabdb"), 9, 1, "frontal1").scan;
  }();
  return scan;
}

TEST(Enroll, TemplateSamplesTheScannedSurface) {
  const EnrollResult r = build_template(face_scan(), "cara1_frontal1.ply", 42);
  EXPECT_GT(r.tmpl.grid.brick_count(), 10u);
  EXPECT_EQ(r.tmpl.meta.source_hash, 42u);
  EXPECT_EQ(r.tmpl.meta.source_name, "cara1_frontal1.ply");
  EXPECT_TRUE(r.registered.has_normals());
  // The registered points lie on the template's zero set (noise 0.15 mm, MPU eps 0.2 mm).
  double sum2 = 0;
  std::size_t valid = 0;
  for (std::size_t i = 0; i < r.registered.points.size(); i += 7) {
    const TemplateSample s = sample(r.tmpl.grid, r.registered.points[i]);
    if (!s.valid) continue;
    ++valid;
    sum2 += static_cast<double>(s.value) * s.value;
  }
  ASSERT_GT(valid, r.registered.points.size() / 7 * 9 / 10);
  EXPECT_LT(std::sqrt(sum2 / static_cast<double>(valid)), 0.3);
}

// The template lives in the canonical frame of its landmarks and holds only the upper
// face; the stored transform maps the scan into it.
TEST(Enroll, TemplateIsTheCanonicalUpperFace) {
  const EnrollResult r = build_template(face_scan(), "cara1_frontal1.ply", 1);
  EXPECT_EQ(r.landmarks, LandmarkMethod::kHk) << r.landmark_note;
  const auto& lm = r.tmpl.meta.landmarks;
  ASSERT_EQ(lm.count("nose_tip"), 1u);
  EXPECT_LT(lm.at("nose_tip").position.norm(), 1e-3f);  // the origin
  EXPECT_GT(lm.at("nose_tip").confidence, 0.0f);
  EXPECT_LT(lm.at("right_eye_inner").position.x(), -10.0f);
  EXPECT_GT(lm.at("left_eye_inner").position.x(), 10.0f);
  EXPECT_GT(lm.at("left_eye_inner").position.y(), 10.0f);
  ASSERT_GT(r.registered.points.size(), 1000u);
  for (const Eigen::Vector3f& p : r.registered.points) ASSERT_TRUE(in_upper_face(p));
  // The stored transform takes the scan's nose-tip region to the origin.
  const Eigen::Matrix4f t = r.tmpl.meta.canonical;
  EXPECT_FALSE(t.isIdentity(1e-3f));
  const Eigen::Matrix3f rot = t.block<3, 3>(0, 0);
  EXPECT_NEAR(rot.determinant(), 1.0f, 1e-4f);
  const Template back = deserialize_template(serialize_template(r.tmpl), "t");
  EXPECT_TRUE(back.meta.canonical.isApprox(t));
  EXPECT_EQ(back.meta.landmarks.size(), 3u);
}

TEST(Enroll, RejectsScansThatAreNotFaces) {
  Scan few;
  for (int i = 0; i < 50; ++i) few.points.emplace_back(static_cast<float>(i), 0.0f, 0.0f);
  expect_error([&] { build_template(few, "few.ply", 0); }, ErrorKind::kParse,
               "few.ply: too few points for a face scan (50, need at least 1000)");
  Scan metres = face_scan();
  for (Eigen::Vector3f& p : metres.points) p *= 0.001f;
  expect_error([&] { build_template(metres, "m.ply", 0); }, ErrorKind::kParse,
               "not a face-sized object: its largest extent is 0.");
  Scan bad = face_scan();
  bad.points[3].x() = std::numeric_limits<float>::quiet_NaN();
  expect_error([&] { build_template(bad, "nan.ply", 0); }, ErrorKind::kParse, "non-finite");
}

TEST(Enroll, StoredTemplateReadsBackEqual) {
  const auto dir = mpuface::testing::temp_dir("");
  const EnrollResult r = build_template(face_scan(), "cara1_frontal1.ply", 7);
  {
    GalleryStore store = GalleryStore::open(dir / "g.db", true);
    store.enroll("cara1", r.tmpl, r.registered);
  }
  GalleryStore store = GalleryStore::open(dir / "g.db", false);
  const auto loaded = store.load_templates();
  ASSERT_EQ(loaded.size(), 1u);
  EXPECT_EQ(loaded[0].row.subject, "cara1");
  EXPECT_EQ(loaded[0].tmpl.grid.codes, r.tmpl.grid.codes);
  EXPECT_EQ(loaded[0].tmpl.grid.brick_index, r.tmpl.grid.brick_index);
  EXPECT_EQ(store.load_scan(loaded[0].row.id).points.size(), r.registered.points.size());
  EXPECT_TRUE(store.check().ok());
}

}  // namespace
}  // namespace mpuface
