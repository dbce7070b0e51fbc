// The landmark detector end to end (host/face/landmarks.hpp): nose tip and inner eye
// corners of synthetic faces against the model's truth, the canonical frame under head rotation
// (the same face captured at known poses must give the same face-fixed frame), and clean
// failures on inputs that are not faces.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <numbers>
#include <string>
#include <vector>

#include "enroll/enroll.hpp"
#include "face/landmarks.hpp"
#include "mpuface/error.hpp"
#include "synth/capture.hpp"
#include "synth/face_model.hpp"
#include "synth/scanner.hpp"
#include "test_util.hpp"

namespace mpuface {
namespace {

using Eigen::Isometry3d;
using Eigen::Vector3d;
using Eigen::Vector3f;

struct Pose {
  float yaw = 0, pitch = 0, roll = 0;  // degrees, the convention of synth/dataset.hpp
};

// One capture of the mean neutral face at an exact pose, through the "clean" scanner: the head
// turned about the neck pivot as capture_scan does it, so scan = pose * model exactly.
struct PosedCapture {
  Scan scan;
  Isometry3d pose = Isometry3d::Identity();  // model space -> scan space
  std::map<std::string, Vector3d> model_truth, scan_truth;
};

PosedCapture capture_posed(const synth::FaceModel& model, const Pose& p) {
  const synth::Preset preset = synth::make_preset("clean");
  const synth::FaceMesh face = synth::instantiate(model, {}, {});
  const Vector3f pivot(0.0f, face.landmarks.at("chin").y() - 20.0f,
                       face.landmarks.at("nose_tip").z() - 100.0f);
  Eigen::Isometry3f pose = Eigen::Isometry3f::Identity();
  pose.linear() = synth::head_rotation(p.yaw, p.pitch, p.roll);
  pose.translation() = pivot - pose.linear() * pivot;

  synth::SceneMesh scene{face.vertices, face.triangles, {}};
  for (Vector3f& v : scene.vertices) v = pose * v;
  synth::RangeImage image = synth::cast_range_image(scene, preset.camera);
  synth::apply_artefacts(image, {}, preset.artefacts, 1);

  PosedCapture c;
  c.scan = synth::range_image_to_scan(image, preset.max_edge_mm);
  c.pose = pose.cast<double>();
  for (const auto& [name, position] : face.landmarks) {
    c.model_truth[name] = position.cast<double>();
    c.scan_truth[name] = c.pose * position.cast<double>();
  }
  return c;
}

const synth::FaceModel& builtin_model() {
  static const synth::FaceModel m = synth::subdivide(synth::builtin_face_model());
  return m;
}

LandmarkResult locate(const Scan& scan) {
  return locate_landmarks(clean_scan(scan, "synthetic", {}), face_mpu_settings());
}

struct Errors {
  double nose = 0, right = 0, left = 0;
};

Errors landmark_errors(const LandmarkResult& r, const PosedCapture& c) {
  return {(r.nose_tip.position - c.scan_truth.at("nose_tip")).norm(),
          (r.right_eye_inner.position - c.scan_truth.at("right_eye_inner")).norm(),
          (r.left_eye_inner.position - c.scan_truth.at("left_eye_inner")).norm()};
}

// How far the face-fixed frame of one capture is from another's: both detected frames composed
// with their known poses give model -> canonical maps, which must agree.
struct FrameAgreement {
  double angle_deg = 0;       // rotation between the two model -> canonical maps
  double translation_mm = 0;  // their offset at the canonical origin (the nose tip)
  double landmark_mm = 0;     // largest canonical-coordinate difference of the true triple
};

FrameAgreement frame_agreement(const LandmarkResult& a, const PosedCapture& ca,
                               const LandmarkResult& b, const PosedCapture& cb) {
  const Isometry3d ma = a.to_canonical * ca.pose, mb = b.to_canonical * cb.pose;
  FrameAgreement f;
  f.angle_deg = rotation_angle_deg(ma.linear() * mb.linear().transpose());
  f.translation_mm = (ma * mb.inverse()).translation().norm();
  for (const char* name : {"nose_tip", "right_eye_inner", "left_eye_inner"}) {
    // The true landmark of each scan, mapped through that scan's detected frame.
    const Vector3d pa = a.to_canonical * ca.scan_truth.at(name);
    const Vector3d pb = b.to_canonical * cb.scan_truth.at(name);
    f.landmark_mm = std::max(f.landmark_mm, (pa - pb).norm());
  }
  return f;
}

struct Detected {
  PosedCapture capture;
  LandmarkResult result;
};

Detected detect_posed(const synth::FaceModel& model, const Pose& p) {
  Detected d{capture_posed(model, p), {}};
  d.result = locate(d.capture.scan);
  return d;
}

// The detected frame against the frame of the true triangle of the same scan (degrees, and mm
// at the canonical origin): how much of a disagreement between captures one capture carries.
FrameAgreement vs_truth_frame(const Detected& d) {
  const Isometry3d truth = canonical_transform({d.capture.scan_truth.at("nose_tip"),
                                                d.capture.scan_truth.at("right_eye_inner"),
                                                d.capture.scan_truth.at("left_eye_inner")});
  FrameAgreement f;
  f.angle_deg = rotation_angle_deg(d.result.to_canonical.linear() * truth.linear().transpose());
  f.translation_mm = (d.result.to_canonical * truth.inverse()).translation().norm();
  return f;
}

const Detected& builtin_frontal() {
  static const Detected d = detect_posed(builtin_model(), {});
  return d;
}

void print_errors(const char* label, const Detected& d) {
  const Errors e = landmark_errors(d.result, d.capture);
  const FrameAgreement t = vs_truth_frame(d);
  std::printf(
      "%-30s %5zu pts %4.0f ms | nose %5.2f  eyes %5.2f %5.2f mm | vs true-triangle "
      "frame %5.2f deg %5.2f mm\n",
      label, d.capture.scan.points.size(), d.result.ms, e.nose, e.right, e.left, t.angle_deg,
      t.translation_mm);
}

// The built-in face's inner eye corner landmark is the inner end of its eye opening
// (|x| = 15 mm), which on this analytic face is not where the concave pit is: the detector
// lands on the eye socket's pit, consistently ~9 mm further out and ~5 mm deeper (canonical
// x +-23.6 vs +-15, z -34.6 vs -29.9, frontal). sfm3448 (what eye_offset_mm is calibrated on)
// is held to the 5 mm; the built-in face to a bound that still catches a pit lost to
// another region.
constexpr double kBuiltinEyeBoundMm = 12.0;

TEST(LandmarksDetect, FrontalSyntheticFaceFindsTheTruth) {
  const Detected& d = builtin_frontal();
  ASSERT_EQ(d.result.method, LandmarkMethod::kHk) << d.result.reason;
  EXPECT_TRUE(d.result.ok());
  EXPECT_TRUE(d.result.nose_tip.found && d.result.right_eye_inner.found &&
              d.result.left_eye_inner.found);
  EXPECT_GT(d.result.confidence, 0.0);
  print_errors("builtin frontal", d);
  const Errors e = landmark_errors(d.result, d.capture);
  EXPECT_LT(e.nose, 4.0);
  EXPECT_LT(e.right, kBuiltinEyeBoundMm);
  EXPECT_LT(e.left, kBuiltinEyeBoundMm);
  // The frame puts the detected tip at the origin and the detected eyes on either side, above.
  const Vector3d n = d.result.to_canonical * d.result.nose_tip.position;
  const Vector3d r = d.result.to_canonical * d.result.right_eye_inner.position;
  const Vector3d l = d.result.to_canonical * d.result.left_eye_inner.position;
  EXPECT_LT(n.norm(), 1e-9);
  EXPECT_LT(r.x(), 0.0);
  EXPECT_GT(l.x(), 0.0);
  EXPECT_GT(r.y(), 0.0);
  EXPECT_GT(l.y(), 0.0);
  EXPECT_LT(r.z(), 0.0);
  EXPECT_LT(l.z(), 0.0);
}

struct PoseCase {
  Pose pose;
  const char* label;
  // The bound is 2 degrees / 2 mm; a larger value marks a pose measured to exceed it
  // (see the comment at the case).
  double max_deg = 2.0, max_mm = 2.0;
};

// One pose: method hk, the landmarks near the truth, and the same face-fixed frame as the
// frontal capture.
void expect_same_frame(const synth::FaceModel& model, const Detected& frontal, const PoseCase& c,
                       double eye_bound_mm) {
  SCOPED_TRACE(c.label);
  const Detected d = detect_posed(model, c.pose);
  ASSERT_EQ(d.result.method, LandmarkMethod::kHk) << d.result.reason;
  const FrameAgreement f = frame_agreement(d.result, d.capture, frontal.result, frontal.capture);
  print_errors(c.label, d);
  std::printf("%-30s frame vs frontal: %5.2f deg, %5.2f mm at the tip, true triple %5.2f mm\n", "",
              f.angle_deg, f.translation_mm, f.landmark_mm);
  const Errors e = landmark_errors(d.result, d.capture);
  EXPECT_LT(e.nose, 4.0);
  EXPECT_LT(e.right, eye_bound_mm);
  EXPECT_LT(e.left, eye_bound_mm);
  EXPECT_LT(f.angle_deg, c.max_deg);
  EXPECT_LT(f.translation_mm, c.max_mm);
  EXPECT_LT(f.landmark_mm, c.max_mm);
}

TEST(LandmarksDetect, RotatedCapturesGiveTheFrontalFrame) {
  const Detected& frontal = builtin_frontal();
  ASSERT_EQ(frontal.result.method, LandmarkMethod::kHk) << frontal.result.reason;
  const PoseCase cases[] = {
      {{0, 20, 0}, "builtin pitch +20"},
      {{0, -20, 0}, "builtin pitch -20"},
      {{0, 40, 0}, "builtin pitch +40"},
      {{0, -40, 0}, "builtin pitch -40"},
      {{15, 0, 0}, "builtin yaw +15"},
      {{-15, 0, 0}, "builtin yaw -15"},
      {{30, 0, 0}, "builtin yaw +30"},
      {{-30, 0, 0}, "builtin yaw -30"},
      {{20, -25, 8}, "builtin yaw 20 pitch -25 roll 8"},
  };
  for (const PoseCase& c : cases)
    expect_same_frame(builtin_model(), frontal, c, kBuiltinEyeBoundMm);
}

TEST(LandmarksDetect, Sfm3448FrontalAndPitched) {
  const std::filesystem::path sfm = testing::sfm3448_dir();
  if (!std::filesystem::exists(sfm / "model.json")) {
    GTEST_SKIP() << "sfm3448 not found at " << sfm << "; skipping";
  }
  const synth::FaceModel model = synth::subdivide(synth::load_fmm(sfm));
  const Detected frontal = detect_posed(model, {});
  ASSERT_EQ(frontal.result.method, LandmarkMethod::kHk) << frontal.result.reason;
  print_errors("sfm3448 frontal", frontal);
  const Errors e = landmark_errors(frontal.result, frontal.capture);
  EXPECT_LT(e.nose, 4.0);
  EXPECT_LT(e.right, 5.0);
  EXPECT_LT(e.left, 5.0);
  // Three landmarks alone gave 1.6-3.5 degrees here (1-2 mm over a ~38 mm eye baseline); the
  // frame's x from the upper face's symmetry plane brings these within the 2 degrees.
  const PoseCase cases[] = {
      {{0, 30, 0}, "sfm3448 pitch +30"},
      {{0, -40, 0}, "sfm3448 pitch -40"},
      {{30, 0, 0}, "sfm3448 yaw +30"},
      {{-15, 0, 0}, "sfm3448 yaw -15"},
      {{20, -25, 8}, "sfm3448 yaw 20 pitch -25 roll 8"},
  };
  for (const PoseCase& c : cases) expect_same_frame(model, frontal, c, 5.0);
}

// ---- inputs that are not faces ----

// A 150 x 150 mm plane facing +z, 1 mm grid.
Scan plane() {
  Scan s;
  for (int i = 0; i <= 150; ++i) {
    for (int j = 0; j <= 150; ++j) {
      s.points.emplace_back(static_cast<float>(i) - 75.0f, static_cast<float>(j) - 75.0f, 0.0f);
      s.normals.emplace_back(0.0f, 0.0f, 1.0f);
    }
  }
  return s;
}

// A sphere of radius 80 mm as a scanner looking along -z sees it: the front hemisphere on a
// 1 mm grid, without the grazing rim.
Scan sphere() {
  Scan s;
  const float r = 80.0f;
  for (int i = -80; i <= 80; ++i) {
    for (int j = -80; j <= 80; ++j) {
      const float x = static_cast<float>(i), y = static_cast<float>(j);
      const float z2 = r * r - x * x - y * y;
      if (z2 <= 0) continue;
      const Vector3f p(x, y, std::sqrt(z2));
      if (p.z() / r < 0.15f) continue;
      s.points.push_back(p);
      s.normals.push_back(p / r);
    }
  }
  return s;
}

bool mentions_nose_or_pits(const std::string& reason) {
  return reason.find("nose") != std::string::npos || reason.find("pit") != std::string::npos;
}

// Not a face: no HK triple, and the symmetry fallback refuses too (a plane or a sphere has no
// nose-like protrusion, half a face no mirror symmetry), so the answer is none with a reason;
// without the fallback as well, saying what was missing.
void expect_no_hk(const Scan& scan, const char* label) {
  SCOPED_TRACE(label);
  const Scan clean = clean_scan(scan, label, {});
  const LandmarkResult r = locate_landmarks(clean, face_mpu_settings());
  std::printf("%s: method %s, reason: %s\n", label, landmark_method_name(r.method),
              r.reason.c_str());
  EXPECT_EQ(r.method, LandmarkMethod::kNone);
  EXPECT_NE(r.reason.find("nothing stands out like a nose"), std::string::npos) << r.reason;
  EXPECT_FALSE(r.right_eye_inner.found || r.left_eye_inner.found);
  LandmarkSettings strict;
  strict.fallback = false;
  const LandmarkResult n = locate_landmarks(clean, face_mpu_settings(), strict);
  EXPECT_EQ(n.method, LandmarkMethod::kNone);
  EXPECT_FALSE(n.ok());
  EXPECT_TRUE(mentions_nose_or_pits(n.reason)) << n.reason;
}

TEST(LandmarksDetect, PlaneGivesNoHkLandmarks) {
  expect_no_hk(plane(), "plane");
}

TEST(LandmarksDetect, SphereGivesNoHkLandmarks) {
  expect_no_hk(sphere(), "sphere");
}

TEST(LandmarksDetect, HalfFaceGivesNoLandmarks) {
  const Detected& frontal = builtin_frontal();
  const double cut = frontal.capture.scan_truth.at("nose_tip").x() + 5.0;
  Scan half = frontal.capture.scan;
  std::vector<char> keep(half.points.size());
  for (std::size_t i = 0; i < keep.size(); ++i) keep[i] = half.points[i].x() <= cut;
  keep_points(half, keep);
  const LandmarkResult r = locate(half);
  std::printf("half face (%zu points): method %s, reason: %s\n", half.points.size(),
              landmark_method_name(r.method), r.reason.c_str());
  EXPECT_EQ(r.method, LandmarkMethod::kNone);
  EXPECT_NE(r.reason.find("not mirror-symmetric"), std::string::npos) << r.reason;
  EXPECT_FALSE(r.right_eye_inner.found || r.left_eye_inner.found);
}

TEST(LandmarksDetect, TinyAndEmptyInputs) {
  // Ten points of a small patch: detect_landmarks on a fit of them answers without landmarks.
  Scan tiny;
  for (int i = 0; i < 10; ++i) {
    const float a = static_cast<float>(i) * 0.7f;
    tiny.points.emplace_back(10.0f * std::cos(a), 10.0f * std::sin(a), 0.3f * a);
    tiny.normals.emplace_back(0.0f, 0.0f, 1.0f);
  }
  MpuSettings few = face_mpu_settings();
  few.min_points = 1;
  const MpuImplicit tiny_fit = MpuImplicit::fit(tiny.points, tiny.normals, few);
  const LandmarkResult t = detect_landmarks(tiny_fit, tiny);
  EXPECT_EQ(t.method, LandmarkMethod::kNone);
  EXPECT_FALSE(t.reason.empty());
  // The probe path refuses to fit so few points, with a clear error.
  testing::expect_error([&] { locate_landmarks(tiny, face_mpu_settings()); }, ErrorKind::kUsage,
                        "too few points");

  // An empty scan (or one without normals) against any fit.
  const LandmarkResult e = detect_landmarks(tiny_fit, Scan{});
  EXPECT_EQ(e.method, LandmarkMethod::kNone);
  EXPECT_FALSE(e.reason.empty());
  Scan bare = tiny;
  bare.normals.clear();
  EXPECT_EQ(detect_landmarks(tiny_fit, bare).method, LandmarkMethod::kNone);
  testing::expect_error([&] { locate_landmarks(Scan{}, face_mpu_settings()); }, ErrorKind::kUsage,
                        "too few points");
}

TEST(LandmarksDetect, InvalidLevelsAreAnError) {
  const Scan p = plane();
  MpuSettings coarse = face_mpu_settings();
  coarse.max_level = 3;
  const MpuImplicit fit = MpuImplicit::fit(p.points, p.normals, coarse);
  LandmarkSettings bad;
  bad.coarse_level = 4;
  bad.fine_level = 3;
  testing::expect_error([&] { detect_landmarks(fit, p, bad); }, ErrorKind::kUsage, "coarse");
  testing::expect_error([&] { locate_landmarks(p, face_mpu_settings(), bad); }, ErrorKind::kUsage,
                        "coarse");
  LandmarkSettings negative;
  negative.coarse_level = -1;
  testing::expect_error([&] { detect_landmarks(fit, p, negative); }, ErrorKind::kUsage, "coarse");
}

}  // namespace
}  // namespace mpuface
