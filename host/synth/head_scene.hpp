// A procedural head around a face model's face (which covers the face only): skull and back of
// the head blended to the face's border, hair cap with an optional fringe, ears, neck, shoulders
// and upper torso, and a background (chair back, wall), so that a depth camera's crop around
// the head sees what real captures see. Sizes are drawn per subject (anthropometric ranges after
// Farkas, "Anthropometry of the Head and Face", 1994); the background per capture.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "synth/face_model.hpp"
#include "synth/scanner.hpp"

namespace mpuface::synth {

struct HeadSceneSettings {
  bool enabled = false;                   // false: the face alone (gavabdb, clean)
  float hair_probability = 0.85f;         // share of subjects with a hair cap (others are bald)
  float fringe_probability = 0.3f;        // ... of those, hair over the top of the forehead
  float dark_hair_probability = 0.6f;     // subjects whose hair infrared cameras do not see
  float dark_clothes_probability = 0.3f;  // subjects whose clothes infrared cameras do not see
  bool torso = true;                      // shoulders and upper torso ...
  float torso_height_mm = 260;            // ... down to this far below the shoulders' top
  float chair_probability = 0.5f;         // captures with a chair back behind the shoulders,
  float chair_half_width_mm = 250;        // ... 0.6-1 x this wide each side of the middle,
  float chair_rise_mm = 250;              // ... its top up to this above the shoulders
  float wall_probability = 0.5f;          // captures with a wall behind the subject
  float wall_min_mm = 250, wall_max_mm = 500;  // the wall's distance behind the nose tip
};

// The subject's head, drawn from its own stream: the same in every capture of the subject.
struct HeadIdentity {
  float head_length_mm = 190;  // glabella to the back of the head
  float head_height_mm = 110;  // the skull's half-height above its centre
  bool hair = true, fringe = false, dark_hair = false, dark_clothes = false;
  float hair_thickness_mm = 10;  // how far the hair stands off the scalp
  float hairline_drop_deg = 0;   // > 0 lowers the hairline all round
  float fringe_mm = 25;          // how far the fringe reaches down the forehead
  float ear_scale = 1, ear_flare_deg = 25;
  float neck_radius_x_mm = 56, neck_radius_z_mm = 54;
  float shoulder_half_width_mm = 205, torso_half_depth_mm = 115, shoulder_drop_mm = 72;
};
HeadIdentity draw_head_identity(const HeadSceneSettings& settings, std::uint64_t subject_seed);

// The parts, in the face model's frame (before the pose): `head` turns with the head, `body`
// (torso, chair) stays; the neck bends between them: vertex v turns by the head pose scaled by
// neck_weight[v] (0 at its bottom inside the torso, 1 at its top inside the skull) about
// neck_axis[v] (the neck's axis at its height), so that it twists rather than shears.
struct HeadScene {
  SceneMesh head, neck, body;
  std::vector<float> neck_weight;
  std::vector<Eigen::Vector3f> neck_axis;
  Eigen::Vector3f skull_centre = Eigen::Vector3f::Zero();  // the head's centre, model frame
  Eigen::Vector3f pivot = Eigen::Vector3f::Zero();         // the neck's axis 20 mm below the chin
};

// `face_scene` (this capture's face, with its hair and beard) is closed where it has holes (the
// mouth: a cavity 10 mm behind the lips) and surrounded by the parts. The subject's `neutral`
// face places the skull, ears, neck and torso, so that they stay put between its captures;
// this capture's `face` blends the skull to its border. `subject_seed` draws the hair's bumps,
// `capture_seed` the chair (with chair_probability).
HeadScene build_head_scene(const FaceMesh& neutral, const FaceMesh& face,
                           const SceneMesh& face_scene, const HeadIdentity& identity,
                           const HeadSceneSettings& settings, std::uint64_t subject_seed,
                           std::uint64_t capture_seed);

// Appends a wall (a square 3 m wide, facing +z) at depth z, tagged kBackground.
void add_wall(SceneMesh& mesh, const Eigen::Vector3f& centre);

// Appends `part` to `mesh` (tags included; an untagged part is `fill`).
void append_mesh(SceneMesh& mesh, const SceneMesh& part, Surface fill = Surface::kSkin);

}  // namespace mpuface::synth
