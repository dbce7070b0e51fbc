// The head scene around a face model's face: the subject's head sizes, the face's holes closed,
// and the parts put together (skull and hair: head_skull.cpp; ears, neck, torso, chair:
// head_body.cpp).
#include "synth/head_scene.hpp"

#include <algorithm>
#include <map>
#include <utility>

#include "synth/head_parts.hpp"
#include "synth/random.hpp"

namespace mpuface::synth {

namespace head {

std::vector<std::vector<std::uint32_t>> boundary_loops(const std::vector<Triangle>& triangles) {
  // A boundary edge belongs to one triangle only; it continues at its end vertex (a manifold
  // border has one boundary edge leaving each border vertex). Edges sorted by their vertex pair.
  struct Edge {
    std::uint64_t pair;  // the smaller vertex index high, the larger low
    std::uint32_t from, to;
    bool operator<(const Edge& o) const { return pair < o.pair; }
  };
  std::vector<Edge> edges;
  edges.reserve(3 * triangles.size());
  for (const Triangle& t : triangles) {
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = t[k], b = t[(k + 1) % 3];
      edges.push_back({(static_cast<std::uint64_t>(std::min(a, b)) << 32) | std::max(a, b), a, b});
    }
  }
  std::sort(edges.begin(), edges.end());
  std::map<std::uint32_t, std::uint32_t> next;
  for (std::size_t i = 0; i < edges.size();) {
    std::size_t j = i + 1;
    while (j < edges.size() && edges[j].pair == edges[i].pair) ++j;
    if (j == i + 1) next[edges[i].from] = edges[i].to;
    i = j;
  }
  std::vector<std::vector<std::uint32_t>> loops;
  while (!next.empty()) {
    std::vector<std::uint32_t> loop;
    std::uint32_t v = next.begin()->first;
    while (true) {
      const auto it = next.find(v);
      if (it == next.end()) break;
      loop.push_back(v);
      v = it->second;
      next.erase(it);
    }
    if (loop.size() >= 3) loops.push_back(std::move(loop));
  }
  std::stable_sort(loops.begin(), loops.end(),
                   [](const auto& a, const auto& b) { return a.size() > b.size(); });
  return loops;
}

}  // namespace head

namespace {

enum Purpose : std::uint64_t { kSizes = 1, kHair, kChair };

// Closes every loop but the outer border (the mouth) with a fan to a point `depth_mm` behind
// the loop's centroid (into the face, -z), tagged kMouth.
void close_holes(SceneMesh& mesh, const std::vector<std::vector<std::uint32_t>>& loops,
                 float depth_mm) {
  if (mesh.surface.empty()) mesh.surface.assign(mesh.triangles.size(), Surface::kSkin);
  for (std::size_t l = 1; l < loops.size(); ++l) {
    Eigen::Vector3f centroid = Eigen::Vector3f::Zero();
    for (const std::uint32_t v : loops[l]) centroid += mesh.vertices[v];
    centroid /= static_cast<float>(loops[l].size());
    const auto c = static_cast<std::uint32_t>(mesh.vertices.size());
    mesh.vertices.push_back(centroid - Eigen::Vector3f(0, 0, depth_mm));
    for (std::size_t k = 0; k < loops[l].size(); ++k) {
      // The loop runs along the border edges' direction; the reverse closes the hole facing out.
      mesh.triangles.push_back({loops[l][(k + 1) % loops[l].size()], loops[l][k], c});
      mesh.surface.push_back(Surface::kMouth);
    }
  }
}

}  // namespace

HeadIdentity draw_head_identity(const HeadSceneSettings& settings, std::uint64_t subject_seed) {
  Rng rng(mix(subject_seed, {kSizes}));
  const auto u = [&](double lo, double hi) { return static_cast<float>(rng.uniform(lo, hi)); };
  HeadIdentity h;
  h.head_length_mm = u(180, 205);
  h.head_height_mm = u(100, 114);
  h.hair = rng.uniform() < settings.hair_probability;
  h.fringe = rng.uniform() < settings.fringe_probability;
  h.dark_hair = rng.uniform() < settings.dark_hair_probability;
  h.dark_clothes = rng.uniform() < settings.dark_clothes_probability;
  h.hair_thickness_mm = u(5, 22);
  h.hairline_drop_deg = u(-4, 10);
  h.fringe_mm = u(15, 40);
  h.ear_scale = u(0.9, 1.15);
  h.ear_flare_deg = u(15, 35);
  h.neck_radius_x_mm = u(50, 62);
  h.neck_radius_z_mm = u(48, 60);
  h.shoulder_half_width_mm = u(185, 225);
  h.torso_half_depth_mm = u(95, 120);
  h.shoulder_drop_mm = u(60, 85);
  return h;
}

void append_mesh(SceneMesh& mesh, const SceneMesh& part, Surface fill) {
  if (mesh.surface.empty()) mesh.surface.assign(mesh.triangles.size(), Surface::kSkin);
  const auto base = static_cast<std::uint32_t>(mesh.vertices.size());
  mesh.vertices.insert(mesh.vertices.end(), part.vertices.begin(), part.vertices.end());
  for (std::size_t t = 0; t < part.triangles.size(); ++t) {
    const Triangle& tri = part.triangles[t];
    mesh.triangles.push_back({tri[0] + base, tri[1] + base, tri[2] + base});
    mesh.surface.push_back(part.surface.empty() ? fill : part.surface[t]);
  }
}

void add_wall(SceneMesh& mesh, const Eigen::Vector3f& centre) {
  constexpr float kHalf = 1500.0f;
  SceneMesh wall;
  for (const float y : {kHalf, -kHalf}) {
    for (const float x : {-kHalf, kHalf})
      wall.vertices.push_back(centre + Eigen::Vector3f(x, y, 0));
  }
  wall.triangles = {{0, 2, 3}, {0, 3, 1}};  // counter-clockwise seen from +z
  append_mesh(mesh, wall, Surface::kBackground);
}

HeadScene build_head_scene(const FaceMesh& neutral, const FaceMesh& face,
                           const SceneMesh& face_scene, const HeadIdentity& identity,
                           const HeadSceneSettings& settings, std::uint64_t subject_seed,
                           std::uint64_t capture_seed) {
  HeadScene scene;
  scene.head = face_scene;
  const auto loops = head::boundary_loops(face.triangles);  // the same for the neutral face
  const std::vector<std::uint32_t> outer = loops.empty() ? std::vector<std::uint32_t>{} : loops[0];
  close_holes(scene.head, loops, 10.0f);
  const head::Skull skull = head::fit_skull(neutral, face, outer, identity);
  scene.skull_centre = skull.centre;
  const SceneMesh face_closed = scene.head;
  head::add_skull_and_hair(scene.head, face_closed, skull, identity, mix(subject_seed, {kHair}));
  head::add_ears(scene.head, skull, neutral, outer, identity);
  head::add_neck(scene, skull, neutral, identity);
  if (settings.torso)
    head::add_torso(scene.body, skull, neutral, identity, settings.torso_height_mm);
  Rng chair_rng(mix(capture_seed, {kChair}));
  if (chair_rng.uniform() < settings.chair_probability) {
    head::add_chair(scene.body, skull, neutral, identity, settings, chair_rng.next());
  }
  return scene;
}

}  // namespace mpuface::synth
