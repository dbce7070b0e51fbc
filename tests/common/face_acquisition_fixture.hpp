// Shared by the depth-camera acquisition tests (tests/face/face_locate_test.cpp,
// face_prepare_depth_test.cpp, face_confirm_frame_test.cpp): built-in faces seen by a face-only
// depth camera (perspective 640 x 480, 800 mm away, 1 mm range noise) or by a preset of
// make_preset (kinect2: the whole head scene), memoised once a process; the same capture turned
// about its nose tip, put in front of a room (a wall 400 mm behind the nose with a nose-like
// knob on it, and a box for the shoulders), made points-only and quantised like a depth camera;
// and frame comparisons.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#include <Eigen/Geometry>

#include "face/frame.hpp"
#include "mpuface/scan.hpp"
#include "synth/capture.hpp"
#include "synth/dataset.hpp"
#include "synth/face_model.hpp"

namespace mpuface::acquisition_test {

inline const synth::FaceModel& builtin_model() {
  static const synth::FaceModel m = synth::subdivide(synth::builtin_face_model());
  return m;
}

// A face-only depth camera, spelled out (the kinect preset as dd9d741 defined it, before the
// depth-camera presets got the head scene) so that recalibrating the presets does not move
// these measurements: a perspective 640 x 480 camera (fx 575.8) 800 mm in front of the origin
// looking along -z, 1 mm of Gaussian range noise, dropouts at grazing angles, holes, spikes,
// some hair over the forehead.
inline synth::Preset face_camera_preset() {
  synth::Preset p;
  p.name = "face-camera-test";
  p.camera.perspective = true;
  p.camera.width = 640;
  p.camera.height = 480;
  p.camera.fx = p.camera.fy = 575.8f;
  p.camera.cx = 319.5f;
  p.camera.cy = 239.5f;
  p.camera.position = Eigen::Vector3f(0.0f, 0.0f, 800.0f);
  p.artefacts.noise_sigma_mm = 1.0f;
  p.artefacts.grazing_cos = 0.3f;
  p.artefacts.grazing_dropout = 0.8f;
  p.artefacts.hole_blobs = 4;
  p.artefacts.hole_radius_mm = 4.0f;
  p.artefacts.eye_hole_probability = 0.2f;
  p.artefacts.spike_fraction = 0.001f;
  p.hair_probability = 0.3f;
  p.hair.coverage = 0.35f;
  p.jitter_mm = 0.3f;
  p.max_edge_mm = 8.0f;
  return p;
}

// The capture of built-in subject `subject`, seed 3, by face_camera_preset() or, with
// `preset` named, by that preset of make_preset (the tests run one after another: no lock
// needed; a reference stays valid as the map grows).
inline const synth::Capture& depth_capture(int subject, const std::string& category,
                                           const std::string& preset = "") {
  static std::map<std::tuple<int, std::string, std::string>, synth::Capture> cache;
  const auto key = std::make_tuple(subject, category, preset);
  if (auto it = cache.find(key); it != cache.end()) return it->second;
  const synth::Preset p = preset.empty() ? face_camera_preset() : synth::make_preset(preset);
  return cache.emplace(key, synth::capture_scan(builtin_model(), p, 3, subject, category))
      .first->second;
}

inline Eigen::Vector3d truth(const synth::Capture& c, const char* name) {
  return c.entry.landmarks.at(name).value().cast<double>();
}

// The frame of the capture's true landmarks (scan space), by the same frame function.
inline Eigen::Isometry3d truth_frame(const synth::Capture& c) {
  return canonical_transform(
      {truth(c, "nose_tip"), truth(c, "right_eye_inner"), truth(c, "left_eye_inner")});
}

inline double angle_between(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return rotation_angle_deg(a.linear() * b.linear().transpose());
}

// The rigid motion p -> R (p - pivot) + pivot.
inline Eigen::Isometry3d turn_about(const Eigen::Matrix3d& r, const Eigen::Vector3d& pivot) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = r;
  t.translation() = pivot - r * pivot;
  return t;
}

// Points and normals moved by `t` (triangles and colours stay).
inline Scan moved(const Scan& s, const Eigen::Isometry3d& t) {
  Scan out = s;
  for (Eigen::Vector3f& p : out.points) p = (t * p.cast<double>()).cast<float>();
  for (Eigen::Vector3f& n : out.normals) n = (t.linear() * n.cast<double>()).cast<float>();
  return out;
}

// The points alone, z rounded to multiples of step_mm (step 0: as they are).
inline Scan points_only(const Scan& s, float step_mm) {
  Scan out;
  out.points = s.points;
  if (step_mm > 0) {
    for (Eigen::Vector3f& p : out.points) p.z() = step_mm * std::round(p.z() / step_mm);
  }
  return out;
}

// The room around the face, as face_camera_preset()'s camera sees it (its intrinsics, 800 mm in
// front of the origin, looking along -z): every pixel the face does not cover that hits the
// wall or the box gets a point there, with 1 mm of range noise. Relative to the nose tip n:
// the wall is the plane z = n.z - 400 over x in n.x +- 300 mm, y in n.y - 250 .. n.y + 250 mm,
// with a knob (a half sphere of radius 20 mm) at n + (220, 120) mm on it, a nose-like peak far
// behind the subject; the box (the shoulders) spans x in n.x +- 180 mm, y from n.y - 150 mm
// down, z from n.z - 250 to n.z - 90 mm.
struct Room {
  Scan scan;                    // face + room, points and normals (face triangles kept)
  std::size_t face_points = 0;  // the face's points come first
  std::size_t wall_points = 0, box_points = 0, knob_points = 0;
  Eigen::Vector3d knob_top = Eigen::Vector3d::Zero();
  double wall_z = 0;
};

inline Room in_a_room(const Scan& face, const Eigen::Vector3d& nose) {
  constexpr float kFx = 575.8f, kCx = 319.5f, kCy = 239.5f, kCameraZ = 800.0f;
  constexpr int kW = 640, kH = 480;
  const auto pixel_of = [&](const Eigen::Vector3f& p) {
    const float d = kCameraZ - p.z();
    return std::make_pair(static_cast<int>(std::lround(kFx * p.x() / d + kCx)),
                          static_cast<int>(std::lround(kCy - kFx * p.y() / d)));
  };
  std::vector<char> covered(kW * kH, 0);
  for (const Eigen::Vector3f& p : face.points) {
    const auto [u, v] = pixel_of(p);
    for (int dv = -1; dv <= 1; ++dv) {
      for (int du = -1; du <= 1; ++du) {
        const int uu = u + du, vv = v + dv;
        if (uu >= 0 && uu < kW && vv >= 0 && vv < kH) covered[vv * kW + uu] = 1;
      }
    }
  }
  Room room;
  room.scan = face;
  room.face_points = face.points.size();
  if (room.scan.normals.empty()) room.scan.normals.assign(face.points.size(), {0.0f, 0.0f, 1.0f});
  const Eigen::Vector3f n = nose.cast<float>();
  const float wall_z = n.z() - 400.0f;
  room.wall_z = wall_z;
  const Eigen::Vector3f knob(n.x() + 220.0f, n.y() + 120.0f, wall_z);
  room.knob_top = (knob + Eigen::Vector3f(0.0f, 0.0f, 20.0f)).cast<double>();
  const Eigen::Vector3f box_lo(n.x() - 180.0f, n.y() - 400.0f, n.z() - 250.0f);
  const Eigen::Vector3f box_hi(n.x() + 180.0f, n.y() - 150.0f, n.z() - 90.0f);
  std::mt19937 rng(12345);
  std::normal_distribution<float> noise(0.0f, 1.0f);
  const Eigen::Vector3f eye(0.0f, 0.0f, kCameraZ);
  for (int v = 0; v < kH; ++v) {
    for (int u = 0; u < kW; ++u) {
      if (covered[v * kW + u]) continue;
      const Eigen::Vector3f dir =
          Eigen::Vector3f((u - kCx) / kFx, (kCy - v) / kFx, -1.0f).normalized();
      float best = 1e30f;
      Eigen::Vector3f normal = Eigen::Vector3f::UnitZ();
      int what = 0;  // 1 wall, 2 box, 3 knob
      // The box: slab test.
      float t0 = 0.0f, t1 = 1e30f;
      int axis = -1;
      bool hit = true;
      for (int a = 0; a < 3 && hit; ++a) {
        const float lo = (box_lo[a] - eye[a]) / dir[a], hi = (box_hi[a] - eye[a]) / dir[a];
        const float near = std::min(lo, hi), far = std::max(lo, hi);
        if (near > t0) {
          t0 = near;
          axis = a;
        }
        t1 = std::min(t1, far);
        hit = t0 <= t1;
      }
      if (hit && axis >= 0 && t0 < best) {
        best = t0;
        normal = Eigen::Vector3f::Zero();
        normal[axis] = dir[axis] < 0 ? 1.0f : -1.0f;
        what = 2;
      }
      // The knob (front half sphere), then the wall.
      const Eigen::Vector3f oc = eye - knob;
      const float b = oc.dot(dir), c = oc.squaredNorm() - 400.0f;
      if (b * b - c >= 0) {
        const float t = -b - std::sqrt(b * b - c);
        const Eigen::Vector3f p = eye + t * dir;
        if (p.z() >= wall_z && t < best) {
          best = t;
          normal = (p - knob).normalized();
          what = 3;
        }
      }
      const float tw = (wall_z - eye.z()) / dir.z();
      const Eigen::Vector3f pw = eye + tw * dir;
      if (tw < best && std::abs(pw.x() - n.x()) <= 300.0f && std::abs(pw.y() - n.y()) <= 250.0f) {
        best = tw;
        normal = Eigen::Vector3f::UnitZ();
        what = 1;
      }
      if (what == 0) continue;
      room.scan.points.push_back(eye + (best + noise(rng)) * dir);
      room.scan.normals.push_back(normal);
      if (room.scan.has_colors()) room.scan.colors.push_back({128, 128, 128});
      room.wall_points += what == 1;
      room.box_points += what == 2;
      room.knob_points += what == 3;
    }
  }
  return room;
}

// A flat plate z = 0 (a 200 x 200 mm grid at 1.5 mm, normals +z), and the front half of a
// sphere of radius r (1.5 mm apart, outward normals): no face.
inline Scan flat_plate() {
  Scan s;
  for (int j = 0; j <= 133; ++j) {
    for (int i = 0; i <= 133; ++i) {
      s.points.emplace_back(-100.0f + 1.5f * i, -100.0f + 1.5f * j, 0.0f);
      s.normals.emplace_back(0.0f, 0.0f, 1.0f);
    }
  }
  return s;
}

inline Scan front_half_sphere(float r) {
  const int n = static_cast<int>(4 * 3.14159265f * r * r / (1.5f * 1.5f));
  Scan s;
  for (int i = 0; i < n; ++i) {
    const float z = 1.0f - (2.0f * i + 1.0f) / static_cast<float>(n);
    if (z < 0) break;
    const float rho = std::sqrt(1.0f - z * z), phi = static_cast<float>(i) * 2.39996323f;
    const Eigen::Vector3f u(rho * std::cos(phi), rho * std::sin(phi), z);
    s.points.push_back(r * u);
    s.normals.push_back(u);
  }
  return s;
}

// Two faces side by side: the capture (subject 4, frontal1), and 200 mm to +x a copy with
// +-1.5 mm of depth noise whose points within 20 mm (x/y) of its nose tip are pushed towards
// the viewer by up to 8 mm. Points only. The face search chooses the first (it fits the mean
// face better) and offers the second, whose nose stands out more, as another frame.
struct TwoFaces {
  Scan scan;
  Eigen::Vector3d tip, other_tip;  // the plain face's nose tip, the pushed one's
};

inline TwoFaces two_faces() {
  const synth::Capture& c = depth_capture(4, "frontal1");
  TwoFaces t;
  t.tip = truth(c, "nose_tip");
  t.other_tip = t.tip + Eigen::Vector3d(200.0, 0.0, 8.0);
  t.scan.points = c.scan.points;
  for (std::size_t i = 0; i < c.scan.points.size(); ++i) {
    const Eigen::Vector3f& p = c.scan.points[i];
    Eigen::Vector3f q = p + Eigen::Vector3f(200.0f, 0.0f, i % 2 ? 1.5f : -1.5f);
    const float r = (p.head<2>() - t.tip.head<2>().cast<float>()).norm();
    if (r < 20.0f) q.z() += 8.0f * (1.0f - r / 20.0f);
    t.scan.points.push_back(q);
  }
  return t;
}

}  // namespace mpuface::acquisition_test
