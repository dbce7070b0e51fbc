#include "synth/capture.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "synth/capture_detail.hpp"

namespace mpuface::synth {

namespace {

constexpr float kDegToRad = 0.017453292519943295f;

using namespace detail;

// The subject's face in this capture, its hair and beard, and the pose.
PosedFace pose_face(const FaceModel& model, const Preset& preset, std::uint64_t seed, int subject,
                    const std::string& category) {
  const std::uint64_t s = static_cast<std::uint64_t>(subject);
  const std::uint64_t c = category_key(category);
  PosedFace p;
  Rng identity_rng(mix(seed, {s, kIdentity}));
  p.identity.resize(model.identity_modes());
  for (float& a : p.identity) a = static_cast<float>(std::clamp(identity_rng.normal(), -3.0, 3.0));
  Rng expression_rng(mix(seed, {s, c, kExpression}));
  p.expression = expression_weights(
      model, category, preset.expression_strength * category_strength(preset, category),
      expression_rng);
  p.face = instantiate(model, p.identity, p.expression);
  FaceMesh& face = p.face;
  if (preset.jitter_mm > 0) add_jitter(face.vertices, preset.jitter_mm, mix(seed, {s, c, kJitter}));
  for (auto& [name, position] : face.landmarks) position = face.vertices[model.landmarks.at(name)];

  p.scene = SceneMesh{face.vertices, face.triangles, {}};
  const Eigen::Vector3f eye_r = face.landmarks.at("right_eye_inner");
  const Eigen::Vector3f eye_l = face.landmarks.at("left_eye_inner");
  // Hair and beard belong to the subject (the same in every capture), drawn in the head frame.
  Rng subject_rng(mix(seed, {s, kHair}));
  if (subject_rng.uniform() < preset.hair_probability) {
    float top = -std::numeric_limits<float>::infinity();
    for (const Eigen::Vector3f& v : face.vertices) top = std::max(top, v.y());
    const float brow_y = 0.5f * (eye_r.y() + eye_l.y()) + 12.0f;
    add_hair(p.scene, top, std::max(10.0f, top - brow_y), preset.hair, mix(seed, {s, kHair, 2}));
  }
  if (subject_rng.uniform() < preset.beard_probability) {
    add_beard(p.scene, face.landmarks.at("mouth_left").y(), preset.beard_amplitude_mm,
              mix(seed, {s, kBeard}));
  }

  Rng pose_rng(mix(seed, {s, c, kPose}));
  p.pose = category_pose(preset, category, pose_rng);
  p.rotation = head_rotation(p.pose.yaw, p.pose.pitch, p.pose.roll);
  // The head turns about the neck: below the chin, behind the face.
  p.pivot = Eigen::Vector3f(0.0f, face.landmarks.at("chin").y() - 20.0f,
                            face.landmarks.at("nose_tip").z() - 100.0f);
  return p;
}

// The face alone through the scanner (gavabdb, clean, custom presets).
Capture capture_face(const FaceModel& model, const Preset& preset, std::uint64_t seed, int subject,
                     const std::string& category, PosedFace& p) {
  const std::uint64_t s = static_cast<std::uint64_t>(subject);
  const std::uint64_t c = category_key(category);
  const auto place = [&](const Eigen::Vector3f& v) { return p.place(v); };
  for (Eigen::Vector3f& v : p.scene.vertices) v = place(v);

  const FaceMesh& face = p.face;
  const Eigen::Vector3f eye_r = face.landmarks.at("right_eye_inner");
  const Eigen::Vector3f eye_l = face.landmarks.at("left_eye_inner");
  const Eigen::Vector3f eye_ro = face.landmarks.at("right_eye_outer");
  const Eigen::Vector3f eye_lo = face.landmarks.at("left_eye_outer");
  ArtefactRegions regions;
  const Eigen::Vector3f up(0.0f, 14.0f, 0.0f);
  regions.eyes = {place(0.5f * (eye_r + eye_ro)), place(0.5f * (eye_l + eye_lo))};
  regions.brows = {place(0.5f * (eye_r + eye_ro) + up), place(0.5f * (eye_l + eye_lo) + up)};
  RangeImage image = cast_range_image(p.scene, preset.camera);
  apply_artefacts(image, regions, preset.artefacts, mix(seed, {s, c, kScan}));

  Capture capture;
  capture.scan = preset.points_only ? range_image_to_points(image)
                                    : range_image_to_scan(image, preset.max_edge_mm);
  ManifestEntry& e = capture.entry;
  e.yaw_deg = p.pose.yaw;
  e.pitch_deg = p.pose.pitch;
  e.roll_deg = p.pose.roll;
  for (std::size_t i = 0; i < p.expression.size(); ++i)
    e.expression[model.expression_names[i]] = p.expression[i];
  // Lateral reach: about one sample spacing (perspective: ~2 mm at the face's distance).
  const float lateral = preset.camera.perspective ? 2.0f : preset.camera.pitch_mm;
  const float depth = 1.0f + 3.0f * preset.artefacts.noise_sigma_mm;
  for (const char* name : kLandmarkNames) {
    const Eigen::Vector3f q = place(face.landmarks.at(name));
    e.landmarks[name] = landmark_visible(image, image.depth, q, lateral, depth)
                            ? std::optional<Eigen::Vector3f>(q)
                            : std::nullopt;
  }
  capture.image = std::move(image);
  return capture;
}

}  // namespace

Eigen::Matrix3f head_rotation(float yaw_deg, float pitch_deg, float roll_deg) {
  // Looking up lifts the nose (+y): a rotation about +x by -pitch. Yaw > 0 moves the nose to +x.
  return (Eigen::AngleAxisf(roll_deg * kDegToRad, Eigen::Vector3f::UnitZ()) *
          Eigen::AngleAxisf(yaw_deg * kDegToRad, Eigen::Vector3f::UnitY()) *
          Eigen::AngleAxisf(-pitch_deg * kDegToRad, Eigen::Vector3f::UnitX()))
      .toRotationMatrix();
}

Capture capture_scan(const FaceModel& model, const Preset& preset, std::uint64_t seed, int subject,
                     const std::string& category) {
  PosedFace posed = pose_face(model, preset, seed, subject, category);
  if (preset.head.enabled || preset.depth.enabled || preset.camera_frame) {
    return capture_head_scene(model, preset, seed, subject, category, std::move(posed));
  }
  return capture_face(model, preset, seed, subject, category, posed);
}

}  // namespace mpuface::synth
