// The head scene's rounded parts: superellipsoids (Barr, "Superquadrics and Angle-Preserving
// Transformations", IEEE CG&A 1981) for the ears, torso and chair, a tube for the neck. Sizes are
// the subject's (head_scene.hpp); positions follow the neutral face and the skull.
#include <algorithm>
#include <cmath>
#include <numbers>

#include <Eigen/Geometry>

#include "synth/head_parts.hpp"
#include "synth/random.hpp"

namespace mpuface::synth::head {

namespace {

constexpr float kPi = std::numbers::pi_v<float>;
constexpr float kDeg = kPi / 180.0f;

float spow(float c, float e) {
  return std::copysign(std::pow(std::fabs(c), e), c);
}

float smoothstep(float t) {
  t = std::clamp(t, 0.0f, 1.0f);
  return t * t * (3.0f - 2.0f * t);
}

float eye_height(const FaceMesh& f) {
  return 0.25f * (f.landmarks.at("right_eye_inner").y() + f.landmarks.at("left_eye_inner").y() +
                  f.landmarks.at("right_eye_outer").y() + f.landmarks.at("left_eye_outer").y());
}

// The top of the shoulders next to the neck, and the torso's centre depth.
float shoulder_top(const FaceMesh& f, const HeadIdentity& id) {
  return f.landmarks.at("chin").y() - id.shoulder_drop_mm;
}
float torso_z(const Skull& s) {
  return s.centre.z() - 80.0f;
}

// Rings of `segments` vertices from the bottom to the top, then the two poles' fans.
void connect_rings(SceneMesh& m, int rings, int segments, bool bottom_pole, bool top_pole) {
  const auto at = [&](int r, int c) {
    return static_cast<std::uint32_t>(r * segments + (c % segments));
  };
  for (int r = 0; r + 1 < rings; ++r) {
    for (int c = 0; c < segments; ++c) {
      m.triangles.push_back({at(r, c), at(r, c + 1), at(r + 1, c + 1)});
      m.triangles.push_back({at(r, c), at(r + 1, c + 1), at(r + 1, c)});
    }
  }
  const auto ring_count = static_cast<std::uint32_t>(rings * segments);
  if (bottom_pole) {
    m.vertices.push_back(m.vertices.front());  // replaced by the caller
    for (int c = 0; c < segments; ++c) m.triangles.push_back({ring_count, at(0, c + 1), at(0, c)});
  }
  if (top_pole) {
    const auto pole = static_cast<std::uint32_t>(m.vertices.size());
    m.vertices.push_back(m.vertices.back());  // replaced by the caller
    for (int c = 0; c < segments; ++c)
      m.triangles.push_back({pole, at(rings - 1, c), at(rings - 1, c + 1)});
  }
}

}  // namespace

SceneMesh superellipsoid(const Eigen::Vector3f& centre, const Eigen::Vector3f& axes, float p,
                         float q, float eta_min, int rings, int segments, Surface tag) {
  SceneMesh m;
  const auto point = [&](float eta, float omega) {
    const float ce = spow(std::cos(eta), 2.0f / q);
    return Eigen::Vector3f(centre.x() + axes.x() * ce * spow(std::cos(omega), 2.0f / p),
                           centre.y() + axes.y() * spow(std::sin(eta), 2.0f / q),
                           centre.z() + axes.z() * ce * spow(std::sin(omega), 2.0f / p));
  };
  const bool bottom_pole = eta_min <= -0.5f * kPi;
  const int first = bottom_pole ? 1 : 0;
  for (int r = first; r < rings; ++r) {
    const float eta = eta_min + (0.5f * kPi - eta_min) * static_cast<float>(r) / rings;
    for (int c = 0; c < segments; ++c) m.vertices.push_back(point(eta, 2.0f * kPi * c / segments));
  }
  connect_rings(m, rings - first, segments, bottom_pole, true);
  if (bottom_pole) m.vertices[m.vertices.size() - 2] = point(-0.5f * kPi, 0);
  m.vertices.back() = point(0.5f * kPi, 0);
  m.surface.assign(m.triangles.size(), tag);
  return m;
}

void add_ears(SceneMesh& head, const Skull& skull, const FaceMesh& neutral,
              const std::vector<std::uint32_t>& outer, const HeadIdentity& id) {
  const float y_ear = 0.5f * (eye_height(neutral) + neutral.landmarks.at("nose_tip").y()) + 5.0f;
  const float s = id.ear_scale, flare = id.ear_flare_deg * kDeg, tilt = 15.0f * kDeg;
  const float height = 31.0f * s, width = 17.0f * s, thickness = 5.0f * s;
  const SceneMesh unit = superellipsoid(Eigen::Vector3f::Zero(), Eigen::Vector3f::Ones(), 2, 2,
                                        -0.5f * kPi, 16, 32, Surface::kEar);
  for (const float side : {1.0f, -1.0f}) {
    // Behind the face's rear edge at ear height (the tragus is about there).
    float z_edge = skull.centre.z();
    float found = 1e9f;
    for (const std::uint32_t v : outer) {
      const Eigen::Vector3f& p = neutral.vertices[v];
      if (side * (p.x() - skull.centre.x()) > 0 && std::fabs(p.y() - y_ear) < 15)
        found = std::min(found, p.z());
    }
    if (found < 1e8f) z_edge = found;
    const Eigen::Vector3f rel(0, y_ear - skull.centre.y(), z_edge - 12.0f * s - skull.centre.z());
    const float fy = rel.y() / skull.axes.y(), fz = rel.z() / skull.axes.z();
    const float fx = std::sqrt(std::max(0.05f, 1.0f - fy * fy - fz * fz));
    const Eigen::Vector3f u =
        Eigen::Vector3f(side * fx * skull.axes.x(), rel.y(), rel.z()).normalized();
    const Eigen::Vector3f attach = skull.centre + skull.radius(u) * u;
    // The ear's plane turned forward by the flare (its back edge stands off the head), its long
    // axis leaning back.
    const Eigen::Vector3f n(side * std::cos(flare), 0, std::sin(flare));
    Eigen::Vector3f up(0, std::cos(tilt), -std::sin(tilt));
    up = (up - up.dot(n) * n).normalized();
    const Eigen::Vector3f w = up.cross(n) * side;
    const Eigen::Vector3f centre = attach + 0.5f * thickness * n + 0.3f * width * w;
    SceneMesh ear = unit;
    for (Eigen::Vector3f& v : ear.vertices) {
      float out = v.z();
      if (out > 0) {  // the concha: a bowl in the outer side, low and forward
        const float a = (v.y() + 0.15f) / 0.45f, b = (v.x() + 0.2f) / 0.5f;
        out -= 1.4f * std::exp(-(a * a + b * b)) * out;
      }
      v = centre + v.x() * width * w + v.y() * height * up + out * thickness * n;
    }
    append_mesh(head, ear, Surface::kEar);
  }
}

void add_neck(HeadScene& scene, const Skull& skull, const FaceMesh& neutral,
              const HeadIdentity& id) {
  SceneMesh& neck = scene.neck;
  const float y_shoulder = shoulder_top(neutral, id), y_chin = neutral.landmarks.at("chin").y();
  const Eigen::Vector3f top(skull.centre.x(), skull.centre.y() - 20.0f, skull.centre.z() - 20.0f);
  const Eigen::Vector3f bottom(skull.centre.x(), y_shoulder - 60.0f, torso_z(skull) + 25.0f);
  constexpr int kSegments = 48;
  const int rings = std::max(2, static_cast<int>(std::ceil((top.y() - bottom.y()) / 4.0f)) + 1);
  const float at_pivot = (y_chin - 20.0f - bottom.y()) / (top.y() - bottom.y());
  scene.pivot = bottom + (top - bottom) * std::clamp(at_pivot, 0.0f, 1.0f);
  for (int r = 0; r < rings; ++r) {
    const Eigen::Vector3f axis = bottom + (top - bottom) * (static_cast<float>(r) / (rings - 1));
    for (int c = 0; c < kSegments; ++c) {
      const float phi = 2.0f * kPi * c / kSegments;
      const Eigen::Vector3f v = axis + Eigen::Vector3f(id.neck_radius_x_mm * std::cos(phi), 0,
                                                       id.neck_radius_z_mm * std::sin(phi));
      neck.vertices.push_back(v);
      scene.neck_axis.push_back(axis);
      scene.neck_weight.push_back(smoothstep((v.y() - y_shoulder) / (y_chin - 10.0f - y_shoulder)));
    }
  }
  connect_rings(neck, rings, kSegments, false, false);
  neck.surface.assign(neck.triangles.size(), Surface::kNeck);
}

void add_torso(SceneMesh& body, const Skull& skull, const FaceMesh& neutral, const HeadIdentity& id,
               float height_mm) {
  // Rounded shoulders: the vertical exponent 3 drops them ~40 mm at 3/4 of the half-width.
  // Cut torso_height_mm below the top: |y / b|^q = 1 - height / b at the lowest latitude.
  constexpr float kHalfHeight = 260.0f, kQ = 3.0f;
  const Eigen::Vector3f centre(skull.centre.x(), shoulder_top(neutral, id) - kHalfHeight,
                               torso_z(skull));
  const float rest = std::clamp(1.0f - height_mm / kHalfHeight, 0.0f, 1.0f);
  const float eta_min = std::asin(std::pow(rest, 0.5f * kQ));
  append_mesh(
      body,
      superellipsoid(
          centre, Eigen::Vector3f(id.shoulder_half_width_mm, kHalfHeight, id.torso_half_depth_mm),
          2.6f, kQ, eta_min, 48, 120, Surface::kCloth),
      Surface::kCloth);
}

void add_chair(SceneMesh& body, const Skull& skull, const FaceMesh& neutral, const HeadIdentity& id,
               const HeadSceneSettings& settings, std::uint64_t seed) {
  Rng rng(seed);
  const float gap = static_cast<float>(rng.uniform(10, 60));
  const float rise = static_cast<float>(rng.uniform(-80, settings.chair_rise_mm));
  const float half_width = settings.chair_half_width_mm * static_cast<float>(rng.uniform(0.6, 1));
  const float top = shoulder_top(neutral, id) + rise, bottom = shoulder_top(neutral, id) - 450;
  const float front = torso_z(skull) - id.torso_half_depth_mm - gap;
  const Eigen::Vector3f centre(skull.centre.x(), 0.5f * (top + bottom), front - 25.0f);
  append_mesh(body,
              superellipsoid(centre, Eigen::Vector3f(half_width, 0.5f * (top - bottom), 25.0f),
                             8.0f, 8.0f, -0.5f * kPi, 32, 64, Surface::kBackground),
              Surface::kBackground);
}

}  // namespace mpuface::synth::head
