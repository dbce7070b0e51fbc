// Scanner presets. gavabdb imitates the Minolta VI-700 laser digitizer captures of GavabDB
// (orthographic, 0.8 mm, light noise, holes at eyes and brows, some hair); its artefact strength
// is calibrated against the papers' classic-ICP results (docs/results.md). The depth cameras
// (kinect, kinect2, realsense) and gavabdb-head are in camera_presets.cpp (docs/sensors.md);
// clean has no artefacts at all.
#include <string>

#include "mpuface/error.hpp"
#include "synth/camera_presets.hpp"
#include "synth/dataset.hpp"

namespace mpuface::synth {

Preset make_preset(const std::string& name) {
  Preset p;
  p.name = name;
  if (name == "clean") {
    p.frontal_jitter_deg = 5;
    p.pose_spread_deg = 0;
    return p;
  }
  if (name == "gavabdb") {
    p.artefacts.noise_sigma_mm = 0.15f;
    p.artefacts.grazing_cos = 0.25f;
    p.artefacts.grazing_dropout = 0.5f;
    p.artefacts.hole_blobs = 2;
    p.artefacts.hole_radius_mm = 3.0f;
    p.artefacts.eye_hole_probability = 0.3f;
    p.artefacts.brow_hole_probability = 0.15f;
    p.artefacts.spike_fraction = 0.0005f;
    p.artefacts.spike_mm = 15.0f;
    p.hair_probability = 0.3f;
    p.hair.coverage = 0.35f;
    p.beard_probability = 0.15f;
    p.beard_amplitude_mm = 0.8f;
    p.jitter_mm = 0.3f;
    // Calibrated against Mahoor's classic-ICP column (docs/results.md): weaker smiles
    // (our sfm3448 smile at full weight was harder than GavabDB's), looking up less steep and
    // looking down steeper than the nominal 35 deg (the whole-face baseline failed up and aced
    // down), and a wider pose spread.
    p.smile_strength = 0.6f;
    p.up_deg = 22.0f;
    p.updown_deg = 40.0f;
    p.pose_spread_deg = 8.0f;
    return p;
  }
  if (name == "gavabdb-head") return gavabdb_head_preset(make_preset("gavabdb"));
  if (name == "kinect") return kinect_preset();
  if (name == "kinect2") return kinect2_preset();
  if (name == "realsense") return realsense_preset();
  std::string known;
  for (const char* n : kPresetNames) known += (known.empty() ? "" : ", ") + std::string(n);
  throw Error(ErrorKind::kUsage, "unknown preset '" + name + "' (known: " + known + ")");
}

}  // namespace mpuface::synth
