// Depth-camera presets (synth/depth_camera.hpp, camera_presets.cpp): points only, determinism,
// kinect2's 4 mm depth steps, the camera frame, landmarks on a frontal capture, flying pixels.
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include <gtest/gtest.h>

#include "synth/capture.hpp"
#include "synth/dataset.hpp"
#include "test_util.hpp"

namespace mpuface::synth {
namespace {

const FaceModel& camera_model() {
  static const FaceModel model = subdivide(builtin_face_model());
  return model;
}

float nearest_point_mm(const Scan& scan, const Eigen::Vector3f& p) {
  float best = 1e30f;
  for (const Eigen::Vector3f& q : scan.points) best = std::min(best, (q - p).squaredNorm());
  return std::sqrt(best);
}

TEST(SynthCamera, CameraPresetsWritePointsOnly) {
  for (const char* name : {"kinect", "kinect2", "realsense"}) {
    const Preset p = make_preset(name);
    EXPECT_TRUE(p.points_only && p.camera.perspective && p.head.enabled) << name;
    const Capture c = capture_scan(camera_model(), p, 3, 1, "frontal1");
    EXPECT_GT(c.scan.points.size(), 3000u) << name;
    EXPECT_TRUE(c.scan.triangles.empty()) << name;
    EXPECT_FALSE(c.scan.has_normals()) << name;
  }
  const Capture laser = capture_scan(camera_model(), make_preset("gavabdb-head"), 3, 1, "frontal1");
  EXPECT_FALSE(laser.scan.triangles.empty());
  EXPECT_TRUE(laser.scan.has_normals());
}

TEST(SynthCamera, SameScansForASeedWhateverTheThreadCount) {
  const auto dir = mpuface::testing::temp_dir("camera_det");
  SynthSettings s;
  s.subjects = 2;
  s.seed = 9;
  s.preset = "kinect2";
  s.camera_frame = true;
  s.categories = {"frontal1", "frontal2"};
  s.out = dir / "a";
  generate_dataset(s);
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  s.out = dir / "b";
  generate_dataset(s);
  omp_set_num_threads(threads);
  for (const auto& entry : std::filesystem::directory_iterator(dir / "a")) {
    const auto name = entry.path().filename();
    EXPECT_EQ(mpuface::testing::read_text(entry.path()),
              mpuface::testing::read_text(dir / "b" / name))
        << name;
  }
  s.seed = 10;
  s.out = dir / "c";
  generate_dataset(s);
  EXPECT_NE(mpuface::testing::read_text(dir / "a" / "cara1_frontal1.ply"),
            mpuface::testing::read_text(dir / "c" / "cara1_frontal1.ply"));
}

// The camera-frame depth of every point of a kinect2 capture, in steps of `step` mm.
double share_off_steps(const Scan& scan, double step) {
  std::size_t off = 0;
  for (const Eigen::Vector3f& q : scan.points) {
    const double r = -q.z() / step;
    if (std::fabs(r - std::round(r)) > 1e-3) ++off;
  }
  return static_cast<double>(off) / static_cast<double>(scan.points.size());
}

TEST(SynthCamera, Kinect2DepthIn4mmSteps) {
  Preset p = make_preset("kinect2");
  p.camera_frame = true;
  const Capture c = capture_scan(camera_model(), p, 4, 2, "frontal1");
  ASSERT_GT(c.scan.points.size(), 3000u);
  EXPECT_EQ(share_off_steps(c.scan, 4.0), 0.0);
  const std::optional<Eigen::Vector3f> tip = c.entry.landmarks.at("nose_tip");
  ASSERT_TRUE(tip.has_value());
  EXPECT_LT(tip->z(), -p.depth.distance_min_mm + 5);  // the nose tip in front of the camera
  EXPECT_GT(tip->z(), -p.depth.distance_max_mm - 5);
  apply_preset_override(p, "depth_step_mm=2");
  const Capture two = capture_scan(camera_model(), p, 4, 2, "frontal1");
  EXPECT_EQ(share_off_steps(two.scan, 2.0), 0.0);
  EXPECT_GT(share_off_steps(two.scan, 4.0), 0.3);
  apply_preset_override(p, "depth_step_mm=0");
  EXPECT_GT(share_off_steps(capture_scan(camera_model(), p, 4, 2, "frontal1").scan, 2.0), 0.9);
}

TEST(SynthCamera, CameraFrameMovesScansAndLandmarksTogether) {
  Preset p = make_preset("kinect2");
  const Capture world = capture_scan(camera_model(), p, 5, 1, "frontal2");
  p.camera_frame = true;
  const Capture camera = capture_scan(camera_model(), p, 5, 1, "frontal2");
  ASSERT_EQ(world.scan.points.size(), camera.scan.points.size());
  const Eigen::Vector3f shift = world.camera_position;
  EXPECT_GT(shift.z(), 600.0f);  // the camera in front of the face
  EXPECT_EQ(camera.camera_position, Eigen::Vector3f::Zero());
  for (std::size_t i = 0; i < world.scan.points.size(); i += 97) {
    EXPECT_LT((world.scan.points[i] - shift - camera.scan.points[i]).norm(), 1e-3f);
  }
  for (const auto& [name, q] : world.entry.landmarks) {
    ASSERT_EQ(q.has_value(), camera.entry.landmarks.at(name).has_value()) << name;
    if (q) {
      EXPECT_LT((*q - shift - *camera.entry.landmarks.at(name)).norm(), 1e-3f) << name;
    }
  }
  // A fixed perspective camera (no placement a capture) gives its own frame, at its position.
  apply_preset_override(p, "depth_camera=0");
  const Capture fixed = capture_scan(camera_model(), p, 5, 1, "frontal2");
  const auto tip = world.entry.landmarks.at("nose_tip"),
             fixed_tip = fixed.entry.landmarks.at("nose_tip");
  ASSERT_TRUE(tip && fixed_tip);
  EXPECT_LT((*tip - p.camera.position - *fixed_tip).norm(), 1e-3f);
  SynthSettings s;
  s.subjects = 1;
  s.camera_frame = true;
  s.out = mpuface::testing::temp_dir("camera_frame");
  mpuface::testing::expect_error([&] { generate_dataset(s); }, ErrorKind::kUsage, "orthographic");
}

TEST(SynthCamera, LandmarksSeenOnAFrontalCapture) {
  const Preset p = make_preset("kinect2");
  int tips = 0, eyes = 0;
  constexpr int kSubjects = 6;
  for (int subject = 1; subject <= kSubjects; ++subject) {
    const Capture c = capture_scan(camera_model(), p, 6, subject, "frontal1");
    for (const auto& [name, q] : c.entry.landmarks) {
      if (q) {
        EXPECT_LT(nearest_point_mm(c.scan, *q), 6.0f) << subject << " " << name;
      }
    }
    tips += c.entry.landmarks.at("nose_tip").has_value();
    eyes += c.entry.landmarks.at("right_eye_inner").has_value() &&
            c.entry.landmarks.at("left_eye_inner").has_value();
  }
  EXPECT_GE(tips, kSubjects - 1);
  EXPECT_GE(eyes, kSubjects - 2);
}

// Pixels whose depth lies between two opposite neighbours', more than 15 mm from each: the
// in-between samples of a silhouette.
int between_pixels(const RangeImage& im) {
  int count = 0;
  const auto z = [&](std::size_t i) { return -im.depth[i] * im.direction[i].z(); };
  for (int r = 1; r + 1 < im.height; ++r) {
    for (int c = 1; c + 1 < im.width; ++c) {
      const std::size_t i = static_cast<std::size_t>(r) * im.width + c;
      if (!im.valid[i]) continue;
      for (const std::size_t step : {std::size_t{1}, static_cast<std::size_t>(im.width)}) {
        const std::size_t a = i - step, b = i + step;
        if (!im.valid[a] || !im.valid[b]) continue;
        const float lo = std::min(z(a), z(b)), hi = std::max(z(a), z(b));
        if (z(i) > lo + 15 && z(i) < hi - 15) {
          ++count;
          break;
        }
      }
    }
  }
  return count;
}

TEST(SynthCamera, FlyingPixelsAtSilhouettes) {
  Preset p = make_preset("kinect2");
  p.head.wall_probability = 1;  // something behind every silhouette
  const int flying = between_pixels(capture_scan(camera_model(), p, 7, 1, "frontal1").image);
  p.depth.flying_probability = 0;
  const int none = between_pixels(capture_scan(camera_model(), p, 7, 1, "frontal1").image);
  EXPECT_GT(flying, 30);
  EXPECT_GT(flying, 3 * none) << none;
}

}  // namespace
}  // namespace mpuface::synth
