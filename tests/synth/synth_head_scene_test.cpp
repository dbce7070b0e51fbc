// The head scene (synth/head_scene.hpp): points beyond the face, the parts tagged, the subject's
// sizes kept between captures, the skull behind the face, whole heads for the laser scanner.
#include <algorithm>
#include <cmath>
#include <set>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "synth/capture.hpp"
#include "synth/dataset.hpp"
#include "synth/head_scene.hpp"

namespace mpuface::synth {
namespace {

const FaceModel& head_model() {
  static const FaceModel model = subdivide(builtin_face_model());
  return model;
}

Eigen::Vector3f extent(const Scan& scan) {
  Eigen::Vector3f lo = scan.points.front(), hi = lo;
  for (const Eigen::Vector3f& q : scan.points) {
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
  }
  return hi - lo;
}

std::set<Surface> seen(const RangeImage& image) {
  std::set<Surface> s;
  for (std::size_t i = 0; i < image.valid.size(); ++i) {
    if (image.valid[i]) s.insert(image.surface[i]);
  }
  return s;
}

TEST(SynthHeadScene, PointsBeyondTheFace) {
  Preset k2 = make_preset("kinect2");
  k2.head.hair_probability = 1;
  const Capture camera = capture_scan(head_model(), k2, 2, 1, "frontal1");
  EXPECT_GT(extent(camera.scan).y(), 250.0f);
  EXPECT_GT(extent(camera.scan).maxCoeff(), 250.0f);
  const Capture laser = capture_scan(head_model(), make_preset("gavabdb-head"), 2, 1, "frontal1");
  const Eigen::Vector3f e = extent(laser.scan);
  EXPECT_GT(e.x(), 300.0f);  // the shoulders
  EXPECT_GT(e.y(), 300.0f);  // head to shoulders
  const std::set<Surface> parts = seen(laser.image);
  for (const Surface s : {Surface::kSkin, Surface::kEar, Surface::kNeck, Surface::kCloth}) {
    EXPECT_TRUE(parts.contains(s)) << static_cast<int>(s);
  }
  EXPECT_TRUE(seen(camera.image).contains(Surface::kHair));
}

TEST(SynthHeadScene, SubjectSizesComeFromTheSubjectsStream) {
  const HeadSceneSettings s;
  const HeadIdentity a = draw_head_identity(s, 11), b = draw_head_identity(s, 11);
  const HeadIdentity c = draw_head_identity(s, 12);
  EXPECT_EQ(a.head_length_mm, b.head_length_mm);
  EXPECT_EQ(a.shoulder_half_width_mm, b.shoulder_half_width_mm);
  EXPECT_NE(a.head_length_mm, c.head_length_mm);
  EXPECT_GE(a.head_length_mm, 180.0f);
  EXPECT_LE(a.head_length_mm, 205.0f);
}

TEST(SynthHeadScene, SkullStaysBehindTheFace) {
  // The face alone and the whole head (no hair), cast with the same rays from several sides:
  // wherever the face alone is hit, the head scene hits the face too, within 0.5 mm.
  std::vector<float> identity(head_model().identity_modes(), 0.0f);
  identity[0] = 1.5f;
  const FaceMesh face = instantiate(head_model(), identity, {});
  const SceneMesh face_scene{face.vertices, face.triangles, {}};
  HeadSceneSettings settings;
  settings.chair_probability = 0;
  HeadIdentity id = draw_head_identity(settings, 5);
  id.hair = false;
  const HeadScene hs = build_head_scene(face, face, face_scene, id, settings, 5, 6);
  SceneMesh whole = hs.head;
  append_mesh(whole, hs.neck);
  append_mesh(whole, hs.body);
  CameraSettings camera;
  camera.perspective = true;
  camera.position = Eigen::Vector3f(0, 0, 600);
  for (const auto& [yaw, pitch] : {std::pair{0.0f, 0.0f}, {60.0f, 0.0f}, {-30.0f, 40.0f}}) {
    const Eigen::Matrix3f r = head_rotation(yaw, pitch, 0);
    SceneMesh a = face_scene, b = whole;
    for (Eigen::Vector3f& v : a.vertices) v = r * v;
    for (Eigen::Vector3f& v : b.vertices) v = r * v;
    const RangeImage ia = cast_range_image(a, camera), ib = cast_range_image(b, camera);
    int compared = 0, off = 0;
    for (std::size_t i = 0; i < ia.valid.size(); ++i) {
      if (!ia.valid[i]) continue;
      ++compared;
      off += !ib.valid[i] || std::fabs(ia.depth[i] - ib.depth[i]) > 0.5f;
    }
    EXPECT_GT(compared, 5000) << yaw << " " << pitch;
    EXPECT_LT(off, compared / 200) << off << " of " << compared << " at " << yaw << " " << pitch;
  }
}

TEST(SynthHeadScene, WholeHeadsLookUpAtChinAndNeck) {
  const Preset p = make_preset("gavabdb-head");
  EXPECT_FALSE(p.points_only);
  for (const char* category : {"arriba", "abajo", "frontal1"}) {
    const Capture c = capture_scan(head_model(), p, 4, 1, category);
    if (std::string(category) != "frontal1") {
      EXPECT_GE(std::fabs(c.entry.pitch_deg), 35.0f) << category;
      EXPECT_LE(std::fabs(c.entry.pitch_deg), 40.0f) << category;
    }
    EXPECT_TRUE(seen(c.image).contains(Surface::kNeck)) << category;
    ASSERT_TRUE(c.entry.landmarks.at("nose_tip").has_value()) << category;
    // Seen landmarks lie on the scanned surface (1 mm grid, light noise).
    for (const auto& [name, q] : c.entry.landmarks) {
      if (!q) continue;
      float best = 1e30f;
      for (const Eigen::Vector3f& s : c.scan.points) best = std::min(best, (s - *q).squaredNorm());
      EXPECT_LT(std::sqrt(best), 1.2f) << category << " " << name;
    }
  }
}

}  // namespace
}  // namespace mpuface::synth
