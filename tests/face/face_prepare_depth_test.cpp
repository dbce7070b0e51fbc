// prepare_face (host/face/prepare_face.cpp) on depth-camera input: face_camera_preset()'s
// built-in captures made points-only (no normals, no triangles), with depth in 4 mm steps, in
// front of a room, and the kinect2 preset's whole-head captures; the measured quality, the
// smoothing, the region, the frame against the truth, non-faces refused, and bit-identical
// results for 1 and 2 OpenMP threads.
#include <gtest/gtest.h>
#include <omp.h>

#include <cstdio>
#include <string>

#include "face/prepare_face.hpp"
#include "face/scan_quality.hpp"
#include "face_acquisition_fixture.hpp"
#include "mpuface/error.hpp"
#include "test_util.hpp"

namespace mpuface {
namespace {

namespace acq = acquisition_test;

bool prepare_mentions(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// Subject 2 frontal1 (face_camera_preset: 1 mm range noise), points only, z in 4 mm steps.
const Scan& quantised_points() {
  static const Scan s = acq::points_only(acq::depth_capture(2, "frontal1").scan, 4.0f);
  return s;
}

// Measured: quality step 4.000, noise 0.468 mm, spacing 1.41 mm; HK landmarks, the frame 6.5
// deg from the true landmarks' frame, the true tip 0.8 mm from its origin.
TEST(FacePrepareDepth, QuantisedPointsOnlyCaptureIsPrepared) {
  const synth::Capture& c = acq::depth_capture(2, "frontal1");
  const Scan& raw = quantised_points();
  ASSERT_FALSE(raw.has_normals());
  ASSERT_TRUE(raw.triangles.empty());
  const PreparedFace f = prepare_face(raw, "depth2.xyz", FaceSettings{});
  const double deg = acq::angle_between(f.to_canonical, acq::truth_frame(c));
  const double tip_mm = (f.to_canonical * acq::truth(c, "nose_tip")).norm();
  std::printf(
      "[ prepare  ] quantised: step %.3f, noise %.3f, spacing %.3f; %s, %.2f deg, tip "
      "%.2f mm; region %zu of %zu\n",
      f.quality.depth_step_mm, f.quality.noise_mm, f.quality.spacing_mm,
      landmark_method_name(f.landmarks.method), deg, tip_mm, f.region_points, raw.points.size());
  EXPECT_EQ(f.quality.points, raw.points.size());
  EXPECT_NEAR(f.quality.depth_step_mm, 4.0, 1e-6);
  EXPECT_GT(f.quality.noise_mm, 0.2);
  EXPECT_LT(f.quality.noise_mm, 2.0);
  EXPECT_NEAR(f.quality.spacing_mm, 1.4, 0.2);  // ~800 mm / 575.8 px
  EXPECT_TRUE(f.location.found) << f.location.reason;
  EXPECT_TRUE(prepare_mentions(f.location.reason, "face located: ")) << f.location.reason;
  EXPECT_TRUE(f.landmarks.ok()) << f.landmarks.reason;
  EXPECT_LT(deg, 10.0);
  EXPECT_LT(tip_mm, 4.0);
  EXPECT_EQ(f.region_points, raw.points.size());  // a face-only capture: the region is all of it
  EXPECT_EQ(f.clean.normals.size(), f.clean.points.size());  // estimated
  EXPECT_GE(f.crop.points.size(), FaceSettings{}.min_crop_points);
}

// The points-only capture without the steps (noise measured 0.59 mm > 0.5): the adapted
// settings smooth it, and the cleaned scan is much smoother than the raw one (measured 0.12 mm).
TEST(FacePrepareDepth, RoughPointsOnlyCaptureIsSmoothed) {
  const synth::Capture& c = acq::depth_capture(2, "frontal1");
  const Scan raw = acq::points_only(c.scan, 0.0f);
  const ScanQuality q = measure_scan(raw);
  ASSERT_GT(q.noise_mm, FaceSettings{}.smooth_above_noise_mm);
  ASSERT_TRUE(adapt_face_settings(FaceSettings{}, q).smooth);
  const PreparedFace f = prepare_face(raw, "depth2.xyz", FaceSettings{});
  const double clean_noise = measure_scan(f.clean).noise_mm;
  std::printf("[ prepare  ] rough: noise %.3f raw, %.3f clean\n", f.quality.noise_mm, clean_noise);
  EXPECT_EQ(f.quality.noise_mm, q.noise_mm);
  EXPECT_EQ(f.quality.depth_step_mm, 0.0);
  EXPECT_LT(clean_noise, 0.5 * f.quality.noise_mm);
  EXPECT_TRUE(f.landmarks.ok()) << f.landmarks.reason;
  EXPECT_LT(acq::angle_between(f.to_canonical, acq::truth_frame(c)), 10.0);
}

// A capture in 4 mm steps with 1 mm noise is smoothed although its measured local-plane noise
// can fall under smooth_above_noise_mm (neighbours on one step fit a plane almost exactly:
// 0.590 -> 0.468 mm for subject 2): the steps' rounding (4 / sqrt(12) mm RMS) turns it on.
TEST(FacePrepareDepth, QuantisedCaptureIsSmoothed) {
  const Scan& raw = quantised_points();
  const PreparedFace f = prepare_face(raw, "depth2.xyz", FaceSettings{});
  EXPECT_TRUE(adapt_face_settings(FaceSettings{}, f.quality).smooth)
      << "noise " << f.quality.noise_mm << ", step " << f.quality.depth_step_mm;
  EXPECT_LT(measure_scan(f.clean).noise_mm, 0.7 * f.quality.noise_mm);
}

// The room: the face is located and cut out of it before the cleaning; what follows sees the
// face alone.
TEST(FacePrepareDepth, CaptureInARoomIsCutToTheFace) {
  const synth::Capture& c = acq::depth_capture(2, "frontal1");
  const acq::Room room = acq::in_a_room(c.scan, acq::truth(c, "nose_tip"));
  const PreparedFace f = prepare_face(room.scan, "room.ply", FaceSettings{});
  ASSERT_TRUE(f.location.found) << f.location.reason;
  EXPECT_EQ(f.region_points, room.face_points);
  EXPECT_LE(f.clean.points.size(), room.face_points);
  EXPECT_TRUE(f.landmarks.ok()) << f.landmarks.reason;
  EXPECT_LT(acq::angle_between(f.to_canonical, acq::truth_frame(c)), 10.0);
  EXPECT_LT((f.to_canonical * acq::truth(c, "nose_tip")).norm(), 4.0);
  // Nothing of the room is left in the canonical crop: it lies within a face's size.
  for (const Eigen::Vector3f& p : f.crop.points) ASSERT_LT(p.norm(), 150.0f);
}

// The kinect2 preset's whole-head capture (points only, 4 mm steps, ~1.2 mm of noise at its
// spacing): the region replaces it, the noise turns smoothing on. Subject 2, measured: noise
// 1.225 mm raw, 0.27 clean; the region 4,500 of 8,221 points; HK finds no eye pair and the
// located frame (method reference) is 4.5 deg from the truth, the tip 1.9 mm from its origin.
TEST(FacePrepareDepth, Kinect2HeadCaptureIsPrepared) {
  const synth::Capture& c = acq::depth_capture(2, "frontal1", "kinect2");
  const PreparedFace f = prepare_face(c.scan, "kinect2.xyz", FaceSettings{});
  const double deg = acq::angle_between(f.to_canonical, acq::truth_frame(c));
  const double tip_mm = (f.to_canonical * acq::truth(c, "nose_tip")).norm();
  const double clean_noise = measure_scan(f.clean).noise_mm;
  std::printf(
      "[ prepare  ] kinect2: step %.3f, noise %.3f raw, %.3f clean; region %zu of %zu; %s, "
      "%.2f deg, tip %.2f mm\n",
      f.quality.depth_step_mm, f.quality.noise_mm, clean_noise, f.region_points,
      c.scan.points.size(), landmark_method_name(f.landmarks.method), deg, tip_mm);
  EXPECT_NEAR(f.quality.depth_step_mm, 4.0, 1e-6);
  EXPECT_GT(f.quality.noise_mm, FaceSettings{}.smooth_above_noise_mm);
  EXPECT_LT(clean_noise, 0.5 * f.quality.noise_mm);  // smoothed
  ASSERT_TRUE(f.location.found) << f.location.reason;
  EXPECT_EQ(f.region_points, cut_face_region(c.scan, f.location, {}).points.size());
  EXPECT_LT(f.region_points, 0.85 * c.scan.points.size());  // the region replaced the scan
  EXPECT_TRUE(f.landmarks.ok()) << f.landmarks.reason;
  EXPECT_LT(deg, 10.0);
  EXPECT_LT(tip_mm, 4.0);
  EXPECT_GE(f.crop.points.size(), FaceSettings{}.min_crop_points);
}

// Without the search the plate and a sphere of r 80 mm are refused as they always were: no
// landmarks, no fallback.
TEST(FacePrepareDepth, PlateAndSphereWithoutTheSearchAreNoFace) {
  FaceSettings s;
  s.locate.enabled = false;
  testing::expect_error([&] { prepare_face(acq::flat_plate(), "plate.ply", s); },
                        ErrorKind::kNoFace, "plate.ply: no landmarks found: ");
  testing::expect_error([&] { prepare_face(acq::front_half_sphere(80.0f), "ball.ply", s); },
                        ErrorKind::kNoFace, "ball.ply: no landmarks found: ");
}

// With the search, too. At dd9d741 prepare_face accepted the plate and the r 80 sphere
// (method 'reference'): locate_face found them (0.546 and 0.514 of the mean face within 4 mm,
// the acceptance then 0.45), HK found no nose, and confirm_or_replace_frame takes the located
// frame whatever its own checks say (the plate's refinement accepted at 16.2 deg, 13.5 mm, but
// fit_mean_face 0.36 of the mean face, faces 0.99-1.00; the sphere's refinement rejected, "too
// large (26.6 deg, 45.6 mm ...)", fit 0.31), so the crops kept 1,759 / 4,438 points and no error
// came. locate_face refuses them since 4402b2f; confirm_or_replace_frame still would not.
TEST(FacePrepareDepth, PlateAndSphereAreNoFace) {
  testing::expect_error([&] { prepare_face(acq::flat_plate(), "plate.ply", FaceSettings{}); },
                        ErrorKind::kNoFace, "plate.ply: no landmarks found: ");
  testing::expect_error(
      [&] { prepare_face(acq::front_half_sphere(80.0f), "ball.ply", FaceSettings{}); },
      ErrorKind::kNoFace, "ball.ply: no landmarks found: ");
}

TEST(FacePrepareDepth, BitIdenticalForOneAndTwoThreads) {
  const Scan& raw = quantised_points();
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  const PreparedFace one = prepare_face(raw, "depth2.xyz", FaceSettings{});
  omp_set_num_threads(2);
  const PreparedFace two = prepare_face(raw, "depth2.xyz", FaceSettings{});
  omp_set_num_threads(threads);
  EXPECT_TRUE(one.to_canonical.matrix() == two.to_canonical.matrix());
  EXPECT_TRUE(one.location.to_canonical.matrix() == two.location.to_canonical.matrix());
  EXPECT_TRUE(one.clean.points == two.clean.points);
  EXPECT_TRUE(one.crop.points == two.crop.points);
  EXPECT_EQ(one.landmarks.method, two.landmarks.method);
  EXPECT_EQ(one.landmarks.reason, two.landmarks.reason);
}

}  // namespace
}  // namespace mpuface
