// The head scene's parts (head_scene.cpp, head_skull.cpp, head_body.cpp): shared shapes and the
// skull's radius field. Internal to the synth module.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "synth/head_scene.hpp"
#include "synth/scanner.hpp"

namespace mpuface::synth::head {

// The skull: an axis-aligned ellipsoid behind the face, blended to the face's outer border.
struct Skull {
  Eigen::Vector3f centre = Eigen::Vector3f::Zero();
  Eigen::Vector3f axes{75, 105, 95};              // semi-axes, mm
  std::vector<Eigen::Vector3f> border_direction;  // unit, from the centre to each border vertex
  std::vector<float> border_offset;               // border radius minus the ellipsoid's there
  float ellipsoid_radius(const Eigen::Vector3f& u) const;
  // The ellipsoid's radius along u plus the border offsets, faded out with the angle from the
  // border; `border_angle` gets the angle (radians) to the nearest border direction.
  float radius(const Eigen::Vector3f& u, float* border_angle = nullptr) const;
};

// The face's boundary loops as vertex chains (the longest first: the outer border).
std::vector<std::vector<std::uint32_t>> boundary_loops(const std::vector<Triangle>& triangles);

// Fits the skull to the neutral face: centre above the eyes, length and height from the
// identity, half-width from the outer border `outer` (least squares), border offsets from
// `face` (the same mesh in this capture's expression).
Skull fit_skull(const FaceMesh& neutral, const FaceMesh& face,
                const std::vector<std::uint32_t>& outer, const HeadIdentity& identity);

// Skull (kScalp) and hair cap (kHair) over every direction from the skull's centre, kept
// behind `face_closed` where it covers them (the face, its holes closed).
void add_skull_and_hair(SceneMesh& head, const SceneMesh& face_closed, const Skull& skull,
                        const HeadIdentity& identity, std::uint64_t seed);

// A superellipsoid |x/a|^p.. (Barr 1981): p the horizontal exponent, q the vertical one;
// latitudes from eta_min to the top pole (radians; -pi/2 = the bottom pole).
SceneMesh superellipsoid(const Eigen::Vector3f& centre, const Eigen::Vector3f& axes, float p,
                         float q, float eta_min, int rings, int segments, Surface tag);

void add_ears(SceneMesh& head, const Skull& skull, const FaceMesh& neutral,
              const std::vector<std::uint32_t>& outer, const HeadIdentity& identity);
// The neck tube, with each vertex's blend weight (0 body .. 1 head) and axis point.
void add_neck(HeadScene& scene, const Skull& skull, const FaceMesh& neutral,
              const HeadIdentity& identity);
void add_torso(SceneMesh& body, const Skull& skull, const FaceMesh& neutral,
               const HeadIdentity& identity, float height_mm);
void add_chair(SceneMesh& body, const Skull& skull, const FaceMesh& neutral,
               const HeadIdentity& identity, const HeadSceneSettings& settings, std::uint64_t seed);

}  // namespace mpuface::synth::head
