// capture_scan for the head-scene and depth-camera presets: the whole head posed about the neck,
// the body and background in place, a depth camera at the head's distance casting the capture
// tool's window (camera frame: the camera at the origin looking along -z), the sensor's errors.
#include <algorithm>
#include <cmath>

#include "mpuface/error.hpp"
#include "synth/capture_detail.hpp"
#include "synth/head_scene.hpp"

namespace mpuface::synth::detail {

namespace {

// The head turned by the pose, the neck bent (each vertex by its share of the pose), the body
// and background as they are.
SceneMesh pose_scene(const HeadScene& hs, const PosedFace& p) {
  SceneMesh world = hs.head;
  for (Eigen::Vector3f& v : world.vertices) v = p.place(v);
  // Neck vertex v at weight w about its axis point a: R_w (v - a) + a, plus w times the
  // translation that makes w = 1 the head's own R (v - pivot) + pivot.
  SceneMesh neck = hs.neck;
  for (std::size_t k = 0; k < neck.vertices.size(); ++k) {
    const float w = hs.neck_weight[k];
    const Eigen::Vector3f& a = hs.neck_axis[k];
    const Eigen::Matrix3f r = head_rotation(w * p.pose.yaw, w * p.pose.pitch, w * p.pose.roll);
    neck.vertices[k] = r * (neck.vertices[k] - a) + a +
                       w * ((p.rotation - Eigen::Matrix3f::Identity()) * (a - p.pivot));
  }
  append_mesh(world, neck, Surface::kNeck);
  append_mesh(world, hs.body, Surface::kCloth);
  return world;
}

// The depth camera for this capture: where it stands (scan frame), the wall behind the subject,
// and the sensor window to cast (the capture tool's crop around the head).
struct Rig {
  Eigen::Vector3f position = Eigen::Vector3f::Zero();
  CameraSettings camera;
};

Rig place_camera(const Preset& preset, const PosedFace& p, const Eigen::Vector3f& skull_centre,
                 SceneMesh& world, std::uint64_t seed) {
  const DepthCameraSettings& d = preset.depth;
  Rng rng(seed);
  // Every number is drawn whether it is used or not, so that one switch leaves the others.
  const double distance =
      rng.uniform(d.distance_min_mm, std::max(d.distance_min_mm, d.distance_max_mm));
  const double ox = rng.uniform(-d.lateral_offset_mm, d.lateral_offset_mm);
  const double oy = rng.uniform(-d.lateral_offset_mm, d.lateral_offset_mm);
  const bool wall = rng.uniform() < preset.head.wall_probability;
  const double behind = rng.uniform(preset.head.wall_min_mm,
                                    std::max(preset.head.wall_min_mm, preset.head.wall_max_mm));
  const Eigen::Vector3f tip = p.place(p.face.landmarks.at("nose_tip"));
  Rig rig;
  rig.position = tip + Eigen::Vector3d(ox, oy, distance).cast<float>();
  if (wall && preset.head.enabled) {
    add_wall(world, Eigen::Vector3f(tip.x(), tip.y(), tip.z() - static_cast<float>(behind)));
  }
  rig.camera = preset.camera;
  rig.camera.position = Eigen::Vector3f::Zero();
  CameraSettings& cam = rig.camera;
  if (d.crop_width_px > 0 && d.crop_height_px > 0) {
    const Eigen::Vector3f target =
        p.place(skull_centre) - Eigen::Vector3f(0, d.crop_down_mm, 0) - rig.position;
    const float u = cam.cx + cam.fx * target.x() / -target.z();
    const float v = cam.cy - cam.fy * target.y() / -target.z();
    const int w = std::min(d.crop_width_px, cam.width), h = std::min(d.crop_height_px, cam.height);
    const int u0 = std::clamp(static_cast<int>(std::lround(u - 0.5f * w)), 0, cam.width - w);
    const int v0 = std::clamp(static_cast<int>(std::lround(v - 0.5f * h)), 0, cam.height - h);
    cam.cx -= static_cast<float>(u0);
    cam.cy -= static_cast<float>(v0);
    cam.width = w;
    cam.height = h;
  }
  for (Eigen::Vector3f& v : world.vertices) v -= rig.position;
  return rig;
}

}  // namespace

Capture capture_head_scene(const FaceModel& model, const Preset& preset, std::uint64_t seed,
                           int subject, const std::string& category, PosedFace p) {
  const std::uint64_t s = static_cast<std::uint64_t>(subject);
  const std::uint64_t c = category_key(category);
  const bool perspective = preset.depth.enabled && preset.camera.perspective;  // placed per capture
  if (preset.depth.enabled && !perspective) {
    throw Error(ErrorKind::kUsage, "preset '" + preset.name + "': a depth camera is perspective");
  }
  SceneMesh world;
  HeadIdentity identity;
  Eigen::Vector3f skull_centre = p.face.landmarks.at("nose_tip");
  if (preset.head.enabled) {
    identity = draw_head_identity(preset.head, mix(seed, {s, kHead}));
    const FaceMesh neutral = instantiate(model, p.identity, {});
    const HeadScene hs = build_head_scene(neutral, p.face, p.scene, identity, preset.head,
                                          mix(seed, {s, kHead}), mix(seed, {s, c, kHead}));
    skull_centre = hs.skull_centre;
    p.pivot = hs.pivot;
    world = pose_scene(hs, p);
  } else {
    world = p.scene;
    for (Eigen::Vector3f& v : world.vertices) v = p.place(v);
  }
  Rig rig;
  rig.camera = preset.camera;
  if (perspective) {
    rig = place_camera(preset, p, skull_centre, world, mix(seed, {s, c, kCamera}));
  } else if (preset.camera.perspective) {  // a fixed camera: cast from it as from the origin
    rig.position = preset.camera.position;
    rig.camera.position = Eigen::Vector3f::Zero();
    for (Eigen::Vector3f& v : world.vertices) v -= rig.position;
  }
  const Eigen::Vector3f shift = -rig.position;  // scan frame -> the frame the image is cast in
  const auto place = [&](const Eigen::Vector3f& v) -> Eigen::Vector3f {
    return p.place(v) + shift;
  };

  const FaceMesh& face = p.face;
  const auto lm = [&](const char* name) { return face.landmarks.at(name); };
  ArtefactRegions regions;
  const Eigen::Vector3f up(0.0f, 14.0f, 0.0f);
  const Eigen::Vector3f eye_r = 0.5f * (lm("right_eye_inner") + lm("right_eye_outer"));
  const Eigen::Vector3f eye_l = 0.5f * (lm("left_eye_inner") + lm("left_eye_outer"));
  regions.eyes = {place(eye_r), place(eye_l)};
  regions.brows = {place(eye_r + up), place(eye_l + up)};

  RangeImage image = cast_range_image(world, rig.camera);
  const std::vector<float> clean = image.depth;  // the hits, before the sensor's errors
  if (preset.depth.enabled) {
    apply_depth_geometry(image, world, preset.depth, {identity.dark_hair, identity.dark_clothes},
                         mix(seed, {s, c, kDepth}));
  }
  apply_artefacts(image, regions, preset.artefacts, mix(seed, {s, c, kScan}));
  if (preset.depth.enabled) apply_depth_noise(image, preset.depth, mix(seed, {s, c, kDepth, 2}));

  Capture capture;
  capture.scan = preset.points_only ? range_image_to_points(image)
                                    : range_image_to_scan(image, preset.max_edge_mm);
  // Written in the camera frame as cast, or moved back into the model's frame.
  const Eigen::Vector3f out = preset.camera_frame ? Eigen::Vector3f::Zero() : rig.position;
  if (!preset.camera_frame && preset.camera.perspective) {
    for (Eigen::Vector3f& q : capture.scan.points) q += out;
  }
  capture.camera_position = preset.camera_frame ? Eigen::Vector3f::Zero() : rig.position;
  ManifestEntry& e = capture.entry;
  e.yaw_deg = p.pose.yaw;
  e.pitch_deg = p.pose.pitch;
  e.roll_deg = p.pose.roll;
  for (std::size_t i = 0; i < p.expression.size(); ++i)
    e.expression[model.expression_names[i]] = p.expression[i];
  for (const char* name : kLandmarkNames) {
    const Eigen::Vector3f q = place(lm(name));
    // Lateral reach: about one sample spacing at the landmark's distance; depth: on the hit
    // before the sensor's errors (seen where that pixel survived them).
    const float lateral = preset.camera.perspective ? std::max(2.0f, 0.75f * -q.z() / rig.camera.fx)
                                                    : preset.camera.pitch_mm;
    e.landmarks[name] = landmark_visible(image, clean, q, lateral, 1.0f)
                            ? std::optional<Eigen::Vector3f>(q + out)
                            : std::nullopt;
  }
  capture.image = std::move(image);
  return capture;
}

}  // namespace mpuface::synth::detail
