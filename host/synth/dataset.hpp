// Synthetic GavabDB-layout datasets: N subjects x the GavabDB categories, each scan from a
// morphable model under a known pose and expression, through the virtual scanner, with a
// manifest of the truth (identity, expression, pose, landmarks).
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mpuface/manifest.hpp"
#include "synth/depth_camera.hpp"
#include "synth/head_scene.hpp"
#include "synth/scanner.hpp"

namespace mpuface::synth {

// The nine GavabDB captures a subject, in file order.
inline constexpr const char* kCategories[] = {
    "frontal1", "frontal2", "arriba", "abajo", "sonrisa", "risa", "gesto", "izquierda", "derecha"};
// More, only where asked for (--categories): the head turned by 45 degrees to either side (what
// real captures often are, between the frontal and the profile captures).
inline constexpr const char* kExtraCategories[] = {"izquierda45", "derecha45"};
// And for yaw sweeps, "yaw<D>" (D: whole degrees in -90..90, e.g. yaw-60): the head turned by D
// (the pose convention below), pitch and roll jittered as for the profiles.
// Whether `category` is one of the above.
bool known_category(const std::string& category);
// The D of a "yaw<D>" category; nullopt for any other name.
std::optional<int> sweep_yaw_deg(const std::string& category);

// Pose convention (degrees, head rotated about the neck): pitch > 0 looks up (chin raised),
// yaw > 0 turns the face towards the subject's left (+x), roll > 0 tilts counter-clockwise as
// the viewer sees it. izquierda (left profile) shows the subject's left cheek: yaw = -90.
struct Preset {
  std::string name;
  CameraSettings camera;
  ArtefactSettings artefacts;
  HairSettings hair;
  float hair_probability = 0;   // share of subjects with hair over the forehead
  float beard_probability = 0;  // share of subjects with a beard
  float beard_amplitude_mm = 0.8f;
  float jitter_mm = 0;            // non-rigid jitter between captures of one subject
  float frontal_jitter_deg = 5;   // frontal1/frontal2: uniform in +-this on each axis
  float updown_deg = 35;          // arriba/abajo pitch
  float up_deg = 0;               // arriba's pitch when > 0 (else updown_deg)
  float pose_spread_deg = 3;      // +-spread around the nominal arriba/abajo/profile pose
  float expression_strength = 1;  // scales every expression weight
  float smile_strength = 1;       // ... and those of one category (sonrisa, risa, gesto)
  float laugh_strength = 1;
  float gesture_strength = 1;
  float max_edge_mm = 3;  // range-grid triangles longer than this stay open
  // Probe poses of the depth-camera presets (0 = frontal_jitter_deg): frontal2's yaw and pitch,
  // uniform in +-frontal2_deg, and those of sonrisa, risa and gesto in +-expression_pose_deg.
  float frontal2_deg = 0;
  float expression_pose_deg = 0;
  HeadSceneSettings head;     // the whole head around the face (off: the face alone)
  DepthCameraSettings depth;  // a depth camera's placement, crop and errors (off: none)
  bool points_only = false;   // write the points alone, as depth cameras give them
  bool camera_frame = false;  // scans and landmarks in the camera frame (perspective only)
};

// The preset names, in the order the usage messages list them.
inline constexpr const char* kPresetNames[] = {"gavabdb", "gavabdb-head", "kinect",
                                               "kinect2", "realsense",    "clean"};

Preset make_preset(const std::string& name);  // one of kPresetNames

// "key=value" overrides of a preset's numbers, keys as dataset.json's "preset" object names them
// (noise_sigma_mm, hole_blobs, hair_probability, expression_strength, pose_spread_deg,
// depth_step_mm, ...; switches take 0 or 1): how the presets were calibrated. Error(kUsage) for
// an unknown key or a bad value.
void apply_preset_override(Preset& preset, const std::string& assignment);

// dataset.json's "preset" object: the name, the camera and every key apply_preset_override
// takes, with its value.
nlohmann::json preset_json(const Preset& preset);

struct SynthSettings {
  std::string model = "builtin";  // "builtin" or an fmm-1 directory
  int subjects = 61;
  std::uint64_t seed = 1;
  std::string preset = "gavabdb";
  std::vector<std::string> preset_overrides;  // apply_preset_override, in order
  std::string format = "ply";  // "ply" (binary, compact) or "wrl" (VRML 2.0, as GavabDB)
  bool camera_frame = false;   // sets the preset's camera_frame (mpuface synth --camera-frame)
  std::filesystem::path out;
  std::vector<std::string> categories;  // empty = all nine
  std::string gallery_category = "frontal1";
};

struct SynthReport {
  std::size_t scans = 0;
  std::size_t points = 0;  // over all scans
  std::size_t min_points = 0, max_points = 0;
  double model_seconds = 0;  // load + subdivide
  double scan_seconds = 0;   // instantiate, scan, mesh, write (all scans)
  Manifest manifest;
};

using Progress = std::function<void(std::size_t done, std::size_t total)>;

// Writes <out>/cara<N>_<category>.<format>, <out>/manifest.csv and <out>/dataset.json. The same
// settings give byte-identical files, whatever the thread count.
SynthReport generate_dataset(const SynthSettings& settings, const Progress& progress = {});

}  // namespace mpuface::synth
