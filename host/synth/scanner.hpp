// The virtual range scanner: Embree ray casting of a mesh into a range image, scan artefacts,
// and the mesh made from the range grid.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "mpuface/scan.hpp"

namespace mpuface::synth {

// Geometry to scan: triangles, each tagged with the surface it belongs to, so that artefacts can
// depend on it (dark hair and clothes are lost by infrared depth cameras, head_scene.hpp).
enum class Surface : std::uint8_t {
  kSkin = 0,        // the face model
  kEye = 1,         // eyeballs (built-in model)
  kHair = 2,        // hair over the forehead (add_hair) or the head scene's hair cap
  kMouth = 3,       // the mouth cavity closing the face model's mouth hole
  kScalp = 4,       // skin of the skull beyond the face (bald parts, behind the ears)
  kEar = 5,         // the ears
  kNeck = 6,        // the neck
  kCloth = 7,       // shoulders and upper torso (clothed)
  kBackground = 8,  // a chair back or a wall behind the subject
};
struct SceneMesh {
  std::vector<Eigen::Vector3f> vertices;
  std::vector<Triangle> triangles;
  std::vector<Surface> surface;  // one per triangle; empty = all skin
};

struct CameraSettings {
  bool perspective = false;  // false: orthographic laser digitizer looking along -z
  // Orthographic: a grid of rays along -z over the mesh's x/y bounding box (plus a margin).
  float pitch_mm = 0.8f;
  float margin_mm = 2.0f;
  // Perspective depth camera at `position` looking along -z (Kinect-like), pixels.
  float fx = 575.8f, fy = 575.8f, cx = 159.5f, cy = 119.5f;
  int width = 320, height = 240;
  Eigen::Vector3f position{0.0f, 0.0f, 700.0f};  // mm
};

// Range image: one ray per pixel, row 0 at the top (+y), column 0 at the left (-x).
struct RangeImage {
  int width = 0, height = 0;
  std::vector<float> depth;                // distance along the ray, mm; valid only where valid
  std::vector<std::uint8_t> valid;         // 1 = a hit that survived the artefacts
  std::vector<Eigen::Vector3f> origin;     // ray origin per pixel
  std::vector<Eigen::Vector3f> direction;  // unit ray direction per pixel
  std::vector<Eigen::Vector3f> normal;     // geometric normal of the hit (unit, facing the ray)
  std::vector<Surface> surface;            // what was hit
  Eigen::Vector3f point(int i) const { return origin[i] + depth[i] * direction[i]; }
};

// Casts the rays (Embree 3, OpenMP over rows). Exact to float precision: no artefacts here.
RangeImage cast_range_image(const SceneMesh& mesh, const CameraSettings& camera);

// Image-space regions (scan-space points, mm) where artefacts concentrate.
struct ArtefactRegions {
  std::vector<Eigen::Vector3f> eyes;   // eye centres (holes with eye_hole_probability)
  std::vector<Eigen::Vector3f> brows;  // eyebrow centres (holes with brow_hole_probability)
};

struct ArtefactSettings {
  float noise_sigma_mm = 0.0f;         // Gaussian range noise along the ray
  float grazing_cos = 0.2f;            // |cos(ray, normal)| below this ...
  float grazing_dropout = 0.0f;        // ... drops the sample with this probability
  int hole_blobs = 0;                  // random blobs
  float hole_radius_mm = 4.0f;         // mean blob radius
  float eye_hole_probability = 0.0f;   // each eye becomes a hole (radius ~ 12 mm)
  float brow_hole_probability = 0.0f;  // each eyebrow becomes a hole (ellipse ~ 25 x 8 mm)
  float spike_fraction = 0.0f;         // share of samples moved by +-spike_mm along the ray
  float spike_mm = 15.0f;
};

// Applies the artefacts in place; deterministic for a seed.
void apply_artefacts(RangeImage& image, const ArtefactRegions& regions,
                     const ArtefactSettings& settings, std::uint64_t seed);

// Geometry artefacts, applied to the face before scanning.
struct HairSettings {
  float coverage = 0.0f;      // 0 = none; share of the forehead height covered from the top
  float roughness_mm = 2.0f;  // amplitude of the hair surface's bumps
  float lift_mm = 4.0f;       // how far the hair stands off the skin
};
// Adds an occluding rough surface over the top of the forehead: the band between
// `forehead_top_y` and forehead_top_y - coverage * forehead_height, tagged Surface::kHair.
void add_hair(SceneMesh& mesh, float forehead_top_y, float forehead_height,
              const HairSettings& settings, std::uint64_t seed);
// Roughens skin vertices below `below_y` (chin and cheeks) by up to amplitude_mm along z.
void add_beard(SceneMesh& mesh, float below_y, float amplitude_mm, std::uint64_t seed);
// Small smooth non-rigid displacement of every vertex (amplitude mm): capture-to-capture jitter.
void add_jitter(std::vector<Eigen::Vector3f>& vertices, float amplitude_mm, std::uint64_t seed);

// The valid pixels as a bare point set (no triangles, no normals), as depth cameras give them.
Scan range_image_to_points(const RangeImage& image);

// Triangulates valid neighbours of the range grid (no edge longer than max_edge_mm, so depth
// jumps and holes stay open), with normals from the mesh (area-weighted, facing the camera).
Scan range_image_to_scan(const RangeImage& image, float max_edge_mm);
// The same, also giving the point index of every pixel (-1 where the pixel made no point).
Scan range_image_to_scan(const RangeImage& image, float max_edge_mm,
                         std::vector<std::int32_t>& pixel_to_point);

}  // namespace mpuface::synth
