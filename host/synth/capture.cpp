#include "synth/capture.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>

#include "mpuface/error.hpp"
#include "synth/random.hpp"

namespace mpuface::synth {

namespace {

constexpr float kDegToRad = 0.017453292519943295f;

// Streams of random numbers, one per purpose, so that changing one artefact leaves the others.
enum Purpose : std::uint64_t { kIdentity = 1, kExpression, kPose, kJitter, kHair, kBeard, kScan };

std::uint64_t category_key(const std::string& category) {
  const auto* it = std::find(std::begin(kCategories), std::end(kCategories), category);
  if (it == std::end(kCategories)) throw Error(ErrorKind::kUsage, "unknown category " + category);
  return static_cast<std::uint64_t>(it - std::begin(kCategories));
}

// Expression roles by name, for fmm-1 models (sfm3448: happiness, surprise, ...) and the
// built-in one (smile, open_mouth, laugh, gestures).
struct ExpressionRoles {
  int smile = -1, open = -1, laugh = -1;
  std::vector<int> gestures;
};

ExpressionRoles expression_roles(const FaceModel& model) {
  ExpressionRoles r;
  r.smile = model.expression_index("smile");
  if (r.smile < 0) r.smile = model.expression_index("happiness");
  r.open = model.expression_index("open_mouth");
  if (r.open < 0) r.open = model.expression_index("surprise");
  r.laugh = model.expression_index("laugh");
  for (int e = 0; e < static_cast<int>(model.expression_count()); ++e) {
    if (e != r.smile && e != r.open && e != r.laugh) r.gestures.push_back(e);
  }
  if (r.gestures.empty() && r.open >= 0) r.gestures.push_back(r.open);
  return r;
}

std::vector<float> expression_weights(const FaceModel& model, const std::string& category,
                                      float strength, Rng& rng) {
  std::vector<float> w(model.expression_count(), 0.0f);
  const ExpressionRoles roles = expression_roles(model);
  const auto set = [&](int e, double lo, double hi) {
    if (e >= 0) w[static_cast<std::size_t>(e)] = static_cast<float>(rng.uniform(lo, hi));
  };
  if (category == "sonrisa") {
    set(roles.smile, 0.7, 1.0);
  } else if (category == "risa") {
    if (roles.laugh >= 0) {
      set(roles.laugh, 0.8, 1.0);
    } else {
      set(roles.smile, 0.8, 1.0);
      set(roles.open, 0.5, 0.8);
    }
  } else if (category == "gesto" && !roles.gestures.empty()) {
    const std::size_t n = roles.gestures.size();
    const std::size_t first = static_cast<std::size_t>(rng.next() % n);
    set(roles.gestures[first], 0.8, 1.0);
    if (n > 1) set(roles.gestures[(first + 1 + rng.next() % (n - 1)) % n], 0.0, 0.4);
  }
  for (float& v : w) v *= strength;
  return w;
}

// The per-category scale of the expression weights (the gavabdb calibration, docs/results.md).
float category_strength(const Preset& p, const std::string& category) {
  if (category == "sonrisa") return p.smile_strength;
  if (category == "risa") return p.laugh_strength;
  if (category == "gesto") return p.gesture_strength;
  return 1.0f;
}

struct Pose {
  float yaw = 0, pitch = 0, roll = 0;
};

Pose category_pose(const Preset& p, const std::string& category, Rng& rng) {
  const auto jitter = [&](float range) { return static_cast<float>(rng.uniform(-range, range)); };
  Pose pose;
  if (category == "arriba" || category == "abajo") {
    const float up = p.up_deg > 0 ? p.up_deg : p.updown_deg;
    pose.pitch = (category == "arriba" ? up : -p.updown_deg) + jitter(p.pose_spread_deg);
    pose.yaw = jitter(p.pose_spread_deg);
    pose.roll = jitter(p.pose_spread_deg);
  } else if (category == "izquierda" || category == "derecha") {
    pose.yaw = (category == "izquierda" ? -90.0f : 90.0f) + jitter(p.pose_spread_deg);
    pose.pitch = jitter(p.pose_spread_deg);
    pose.roll = jitter(p.pose_spread_deg);
  } else {
    pose.yaw = jitter(p.frontal_jitter_deg);
    pose.pitch = jitter(p.frontal_jitter_deg);
    pose.roll = jitter(p.frontal_jitter_deg);
  }
  return pose;
}

// A landmark is seen when a valid ray passes within `lateral` of it and hits within `depth` of
// it along the ray: not in a hole, not behind hair or the nose, not turned away. Steep surfaces
// (a profile's nose tip) count as seen even where the samples around them are sparse.
bool landmark_visible(const RangeImage& image, const Eigen::Vector3f& p, float lateral,
                      float depth) {
  for (int i = 0; i < image.width * image.height; ++i) {
    if (!image.valid[static_cast<std::size_t>(i)]) continue;
    const Eigen::Vector3f& o = image.origin[static_cast<std::size_t>(i)];
    const Eigen::Vector3f& d = image.direction[static_cast<std::size_t>(i)];
    const float t = (p - o).dot(d);
    if ((p - o - t * d).squaredNorm() > lateral * lateral) continue;
    if (std::fabs(image.depth[static_cast<std::size_t>(i)] - t) <= depth) return true;
  }
  return false;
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
  const std::uint64_t s = static_cast<std::uint64_t>(subject);
  const std::uint64_t c = category_key(category);
  Rng identity_rng(mix(seed, {s, kIdentity}));
  std::vector<float> identity(model.identity_modes());
  for (float& a : identity) a = static_cast<float>(std::clamp(identity_rng.normal(), -3.0, 3.0));
  Rng expression_rng(mix(seed, {s, c, kExpression}));
  const std::vector<float> expression = expression_weights(
      model, category, preset.expression_strength * category_strength(preset, category),
      expression_rng);
  FaceMesh face = instantiate(model, identity, expression);
  if (preset.jitter_mm > 0) add_jitter(face.vertices, preset.jitter_mm, mix(seed, {s, c, kJitter}));
  for (auto& [name, position] : face.landmarks) position = face.vertices[model.landmarks.at(name)];

  SceneMesh scene{face.vertices, face.triangles, {}};
  const Eigen::Vector3f eye_r = face.landmarks.at("right_eye_inner");
  const Eigen::Vector3f eye_l = face.landmarks.at("left_eye_inner");
  const Eigen::Vector3f eye_ro = face.landmarks.at("right_eye_outer");
  const Eigen::Vector3f eye_lo = face.landmarks.at("left_eye_outer");
  // Hair and beard belong to the subject (the same in every capture), drawn in the head frame.
  Rng subject_rng(mix(seed, {s, kHair}));
  if (subject_rng.uniform() < preset.hair_probability) {
    float top = -std::numeric_limits<float>::infinity();
    for (const Eigen::Vector3f& v : face.vertices) top = std::max(top, v.y());
    const float brow_y = 0.5f * (eye_r.y() + eye_l.y()) + 12.0f;
    add_hair(scene, top, std::max(10.0f, top - brow_y), preset.hair, mix(seed, {s, kHair, 2}));
  }
  if (subject_rng.uniform() < preset.beard_probability) {
    add_beard(scene, face.landmarks.at("mouth_left").y(), preset.beard_amplitude_mm,
              mix(seed, {s, kBeard}));
  }

  Rng pose_rng(mix(seed, {s, c, kPose}));
  const Pose pose = category_pose(preset, category, pose_rng);
  const Eigen::Matrix3f rotation = head_rotation(pose.yaw, pose.pitch, pose.roll);
  // The head turns about the neck: below the chin, behind the face.
  const Eigen::Vector3f pivot(0.0f, face.landmarks.at("chin").y() - 20.0f,
                              face.landmarks.at("nose_tip").z() - 100.0f);
  const auto place = [&](const Eigen::Vector3f& v) -> Eigen::Vector3f {
    return rotation * (v - pivot) + pivot;
  };
  for (Eigen::Vector3f& v : scene.vertices) v = place(v);

  ArtefactRegions regions;
  const Eigen::Vector3f up(0.0f, 14.0f, 0.0f);
  regions.eyes = {place(0.5f * (eye_r + eye_ro)), place(0.5f * (eye_l + eye_lo))};
  regions.brows = {place(0.5f * (eye_r + eye_ro) + up), place(0.5f * (eye_l + eye_lo) + up)};
  RangeImage image = cast_range_image(scene, preset.camera);
  apply_artefacts(image, regions, preset.artefacts, mix(seed, {s, c, kScan}));

  Capture capture;
  capture.scan = range_image_to_scan(image, preset.max_edge_mm);
  ManifestEntry& e = capture.entry;
  e.yaw_deg = pose.yaw;
  e.pitch_deg = pose.pitch;
  e.roll_deg = pose.roll;
  for (std::size_t i = 0; i < expression.size(); ++i)
    e.expression[model.expression_names[i]] = expression[i];
  // Lateral reach: about one sample spacing (perspective: ~2 mm at the face's distance).
  const float lateral = preset.camera.perspective ? 2.0f : preset.camera.pitch_mm;
  const float depth = 1.0f + 3.0f * preset.artefacts.noise_sigma_mm;
  for (const char* name : kLandmarkNames) {
    const Eigen::Vector3f p = place(face.landmarks.at(name));
    e.landmarks[name] = landmark_visible(image, p, lateral, depth)
                            ? std::optional<Eigen::Vector3f>(p)
                            : std::nullopt;
  }
  return capture;
}

}  // namespace mpuface::synth
