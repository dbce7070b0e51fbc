// Scanner presets. gavabdb imitates the Minolta VI-700 laser digitizer captures of GavabDB
// (orthographic, 0.8 mm, light noise, holes at eyes and brows, some hair); its artefact strength
// is calibrated against the papers' classic-ICP results (docs/results.md). kinect is a perspective
// depth camera; clean has no artefacts at all.
#include <cstdlib>
#include <map>

#include "mpuface/error.hpp"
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
  if (name == "kinect") {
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
  throw Error(ErrorKind::kUsage, "unknown preset '" + name + "' (gavabdb, kinect or clean)");
}

void apply_preset_override(Preset& p, const std::string& assignment) {
  const std::size_t eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw Error(ErrorKind::kUsage, "preset override '" + assignment + "' is not key=value");
  }
  const std::string key = assignment.substr(0, eq), text = assignment.substr(eq + 1);
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || !(v >= 0) || v > 1e6) {
    throw Error(ErrorKind::kUsage,
                "preset override '" + assignment + "': the value must be a non-negative number");
  }
  auto& a = p.artefacts;
  const std::map<std::string, float*> floats = {{"noise_sigma_mm", &a.noise_sigma_mm},
                                                {"grazing_cos", &a.grazing_cos},
                                                {"grazing_dropout", &a.grazing_dropout},
                                                {"hole_radius_mm", &a.hole_radius_mm},
                                                {"eye_hole_probability", &a.eye_hole_probability},
                                                {"brow_hole_probability", &a.brow_hole_probability},
                                                {"spike_fraction", &a.spike_fraction},
                                                {"spike_mm", &a.spike_mm},
                                                {"hair_probability", &p.hair_probability},
                                                {"hair_coverage", &p.hair.coverage},
                                                {"beard_probability", &p.beard_probability},
                                                {"beard_amplitude_mm", &p.beard_amplitude_mm},
                                                {"jitter_mm", &p.jitter_mm},
                                                {"frontal_jitter_deg", &p.frontal_jitter_deg},
                                                {"updown_deg", &p.updown_deg},
                                                {"up_deg", &p.up_deg},
                                                {"pose_spread_deg", &p.pose_spread_deg},
                                                {"expression_strength", &p.expression_strength},
                                                {"smile_strength", &p.smile_strength},
                                                {"laugh_strength", &p.laugh_strength},
                                                {"gesture_strength", &p.gesture_strength},
                                                {"max_edge_mm", &p.max_edge_mm}};
  if (const auto it = floats.find(key); it != floats.end()) {
    *it->second = static_cast<float>(v);
  } else if (key == "hole_blobs") {
    a.hole_blobs = static_cast<int>(v);
  } else {
    std::string known = "hole_blobs";
    for (const auto& [k, ptr] : floats) known += ", " + k;
    throw Error(ErrorKind::kUsage,
                "preset override '" + assignment + "': unknown key (known: " + known + ")");
  }
}

}  // namespace mpuface::synth
