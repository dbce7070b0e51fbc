// The skull behind the face and the hair cap over it: a grid over every direction from the
// skull's centre (poles at the ears, where they are hidden), the ellipsoid's radius blended to
// the face's border, kept behind the face where the face covers it.
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "embree/embree_scene.hpp"
#include "synth/hash_noise.hpp"
#include "synth/head_parts.hpp"

namespace mpuface::synth::head {

namespace {

constexpr float kDeg = std::numbers::pi_v<float> / 180.0f;
constexpr int kRows = 120, kColumns = 240;  // 1.5 degrees: ~2.6 mm at 100 mm
constexpr float kFadeRad = 20.0f * kDeg;    // the border offsets fade out over this angle
constexpr float kLocalRad = 1.2f * kDeg;    // ... averaged over border points this close

float smoothstep(float t) {
  t = std::clamp(t, 0.0f, 1.0f);
  return t * t * (3.0f - 2.0f * t);
}

// Direction of grid vertex (row, column); rows from the +x pole (0) to the -x pole (kRows).
Eigen::Vector3f grid_direction(int row, int column) {
  const float theta = std::numbers::pi_v<float> * static_cast<float>(row) / kRows;
  const float phi = 2.0f * std::numbers::pi_v<float> * static_cast<float>(column) / kColumns;
  return {std::cos(theta), std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi)};
}

// The hairline's elevation (degrees above the skull centre's horizontal plane) at azimuth
// |alpha| degrees from the front: over the forehead, above the ears, down to the nape.
float hairline_deg(float alpha_deg) {
  static constexpr float kAt[][2] = {{0, 12}, {40, 12}, {80, 6}, {105, 6}, {150, -40}, {180, -45}};
  for (std::size_t k = 1; k < std::size(kAt); ++k) {
    if (alpha_deg <= kAt[k][0]) {
      const float t = (alpha_deg - kAt[k - 1][0]) / (kAt[k][0] - kAt[k - 1][0]);
      return kAt[k - 1][1] + t * (kAt[k][1] - kAt[k - 1][1]);
    }
  }
  return kAt[std::size(kAt) - 1][1];
}

struct GridVertex {
  Eigen::Vector3f direction;
  float skull_r = 0;  // the skull's radius
  float face_t = -1;  // distance to the face along the direction (-1: the face is not there)
  float hair_r = -1;  // the hair's radius (-1: no hair)
};

}  // namespace

float Skull::ellipsoid_radius(const Eigen::Vector3f& u) const {
  return 1.0f / u.cwiseQuotient(axes).norm();
}

float Skull::radius(const Eigen::Vector3f& u, float* border_angle) const {
  float best = -2.0f;
  for (const Eigen::Vector3f& b : border_direction) best = std::max(best, u.dot(b));
  const float nearest = std::acos(std::clamp(best, -1.0f, 1.0f));
  if (border_angle) *border_angle = nearest;
  const float r = ellipsoid_radius(u);
  if (border_direction.empty() || nearest > 3.0f * kFadeRad) return r;
  const float reach = std::cos(nearest + 3.0f * kLocalRad);
  double sum = 0, weight = 0;
  for (std::size_t k = 0; k < border_direction.size(); ++k) {
    const float d = u.dot(border_direction[k]);
    if (d < reach) continue;
    const float a = (std::acos(std::clamp(d, -1.0f, 1.0f)) - nearest) / kLocalRad;
    const double w = std::exp(-static_cast<double>(a * a));
    sum += w * border_offset[k];
    weight += w;
  }
  const float fade = std::exp(-(nearest / kFadeRad) * (nearest / kFadeRad));
  return r + (weight > 0 ? static_cast<float>(sum / weight) * fade : 0.0f);
}

Skull fit_skull(const FaceMesh& neutral, const FaceMesh& face,
                const std::vector<std::uint32_t>& outer, const HeadIdentity& identity) {
  const auto lm = [&](const char* name) { return neutral.landmarks.at(name); };
  const float eye_y = 0.25f * (lm("right_eye_inner").y() + lm("left_eye_inner").y() +
                               lm("right_eye_outer").y() + lm("left_eye_outer").y());
  const Eigen::Vector3f bridge = lm("nose_bridge");
  float glabella_z = bridge.z();  // the most forward point between the brows
  for (const Eigen::Vector3f& v : neutral.vertices) {
    if (std::fabs(v.x() - bridge.x()) < 10 && v.y() > bridge.y() && v.y() < bridge.y() + 25)
      glabella_z = std::max(glabella_z, v.z());
  }
  Skull s;
  float mean_x = 0;
  for (const std::uint32_t v : outer) mean_x += neutral.vertices[v].x();
  if (!outer.empty()) mean_x /= static_cast<float>(outer.size());
  s.centre = Eigen::Vector3f(mean_x, eye_y + 15.0f, glabella_z - 0.5f * identity.head_length_mm);
  s.axes = Eigen::Vector3f(75.0f, identity.head_height_mm, 0.5f * identity.head_length_mm);
  // Half-width: least squares of ((x - cx) / ax)^2 = 1 - ((y - cy) / ay)^2 - ((z - cz) / az)^2
  // over the border vertices where the right side is well away from 0.
  double num = 0, den = 0;
  for (const std::uint32_t v : outer) {
    const Eigen::Vector3f d = neutral.vertices[v] - s.centre;
    const float rhs = 1.0f - (d.y() / s.axes.y()) * (d.y() / s.axes.y()) -
                      (d.z() / s.axes.z()) * (d.z() / s.axes.z());
    if (rhs < 0.15f) continue;
    num += static_cast<double>(rhs) * d.x() * d.x();
    den += static_cast<double>(d.x()) * d.x() * d.x() * d.x();
  }
  if (num > 0 && den > 0)
    s.axes.x() = std::clamp(static_cast<float>(std::sqrt(den / num)), 62.0f, 90.0f);
  for (const std::uint32_t v : outer) {
    const Eigen::Vector3f d = face.vertices[v] - s.centre;
    const Eigen::Vector3f u = d.normalized();
    s.border_direction.push_back(u);
    s.border_offset.push_back(d.norm() - s.ellipsoid_radius(u));
  }
  return s;
}

void add_skull_and_hair(SceneMesh& head, const SceneMesh& face_closed, const Skull& skull,
                        const HeadIdentity& identity, std::uint64_t seed) {
  // Vertex k: the two poles first (+x, -x), then rows 1..kRows-1 of kColumns each.
  std::vector<GridVertex> grid;
  grid.push_back({Eigen::Vector3f::UnitX()});
  grid.push_back({-Eigen::Vector3f::UnitX()});
  for (int r = 1; r < kRows; ++r) {
    for (int c = 0; c < kColumns; ++c) grid.push_back({grid_direction(r, c)});
  }
  const auto at = [](int r, int c) -> std::uint32_t {
    if (r == 0) return 0;
    if (r == kRows) return 1;
    return static_cast<std::uint32_t>(2 + (r - 1) * kColumns + (c % kColumns));
  };
  std::vector<Eigen::Vector3f> origins(grid.size(), skull.centre), directions;
  for (const GridVertex& g : grid) directions.push_back(g.direction);
  std::vector<RayHit> hits(grid.size());
  {
    const EmbreeScene scene(face_closed.vertices, face_closed.triangles, "head scene");
    scene.intersect(origins, directions, hits);
  }
  float top_y = -std::numeric_limits<float>::infinity();  // the face's top near the midline
  for (const Eigen::Vector3f& v : face_closed.vertices) {
    if (std::fabs(v.x() - skull.centre.x()) < 30) top_y = std::max(top_y, v.y());
  }
  const int n = static_cast<int>(grid.size());
#pragma omp parallel for schedule(static)
  for (int k = 0; k < n; ++k) {
    GridVertex& g = grid[static_cast<std::size_t>(k)];
    float border = 0;
    g.skull_r = skull.radius(g.direction, &border);
    const bool covered = hits[static_cast<std::size_t>(k)].hit();
    if (covered) {
      g.face_t = hits[static_cast<std::size_t>(k)].t;
      // Over the face's last ~2 degrees the skull lies 0.3 mm over it, so that the two meet
      // without a gap for rays grazing past the face's edge; further in, well behind it.
      const float inset = -0.3f + 8.3f * smoothstep(border / (8.0f * kDeg));
      g.skull_r = border < 2.0f * kDeg ? g.face_t - inset : std::min(g.skull_r, g.face_t - inset);
    }
    if (!identity.hair) continue;
    const Eigen::Vector3f& u = g.direction;
    const float elevation = std::asin(std::clamp(u.y(), -1.0f, 1.0f)) / kDeg;
    const float alpha = std::fabs(std::atan2(u.x(), u.z())) / kDeg;
    float ramp = 0, base = g.skull_r;
    if (!covered) {
      ramp = smoothstep((elevation - hairline_deg(alpha) + identity.hairline_drop_deg) / 8.0f);
    } else if (identity.fringe && alpha < 55) {
      const float y = skull.centre.y() + g.face_t * u.y();
      ramp = smoothstep((y - (top_y - identity.fringe_mm)) / 8.0f);
      base = g.face_t;
    }
    if (!(ramp > 0)) continue;
    // Strands: value noise in mm along the head (elongated down the head) and a finer grain.
    const double x = 100.0 * alpha * kDeg * (u.x() < 0 ? -1 : 1), y = 100.0 * elevation * kDeg;
    const double bump = 0.6 * hash_value_noise(x, y, 6.0, 14.0, seed, 1) +
                        0.4 * hash_value_noise(x, y, 3.0, 3.0, seed, 2);
    const float thickness =
        covered ? 2.0f + 0.3f * identity.hair_thickness_mm : identity.hair_thickness_mm;
    g.hair_r = base + std::max(0.5f, ramp * thickness * static_cast<float>(0.7 + 0.6 * bump));
  }
  SceneMesh skull_mesh, hair_mesh;
  std::vector<std::int64_t> hair_index(grid.size(), -1);
  for (std::size_t k = 0; k < grid.size(); ++k) {
    skull_mesh.vertices.push_back(skull.centre + grid[k].skull_r * grid[k].direction);
    if (grid[k].hair_r > 0) {
      hair_index[k] = static_cast<std::int64_t>(hair_mesh.vertices.size());
      hair_mesh.vertices.push_back(skull.centre + grid[k].hair_r * grid[k].direction);
    }
  }
  const auto add = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c) {
    if (a == b || b == c || a == c) return;
    skull_mesh.triangles.push_back({a, b, c});
    if (hair_index[a] >= 0 && hair_index[b] >= 0 && hair_index[c] >= 0) {
      hair_mesh.triangles.push_back({static_cast<std::uint32_t>(hair_index[a]),
                                     static_cast<std::uint32_t>(hair_index[b]),
                                     static_cast<std::uint32_t>(hair_index[c])});
    }
  };
  for (int r = 0; r < kRows; ++r) {
    for (int c = 0; c < kColumns; ++c) {
      add(at(r, c), at(r + 1, c), at(r + 1, c + 1));
      add(at(r, c), at(r + 1, c + 1), at(r, c + 1));
    }
  }
  append_mesh(head, skull_mesh, Surface::kScalp);
  append_mesh(head, hair_mesh, Surface::kHair);
}

}  // namespace mpuface::synth::head
