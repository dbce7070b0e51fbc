// The preset's named numbers and switches: one table for the --set overrides and for
// dataset.json's "preset" object, so that every field a run can change is recorded with it.
#include <cstdlib>
#include <string>
#include <type_traits>

#include "mpuface/error.hpp"
#include "synth/dataset.hpp"

namespace mpuface::synth {

namespace {

// Calls f(key, field) for every named field of p (Preset or const Preset).
template <typename P, typename F>
void for_each_field(P& p, F&& f) {
  auto& a = p.artefacts;
  f("noise_sigma_mm", a.noise_sigma_mm);
  f("grazing_cos", a.grazing_cos);
  f("grazing_dropout", a.grazing_dropout);
  f("hole_blobs", a.hole_blobs);
  f("hole_radius_mm", a.hole_radius_mm);
  f("eye_hole_probability", a.eye_hole_probability);
  f("brow_hole_probability", a.brow_hole_probability);
  f("spike_fraction", a.spike_fraction);
  f("spike_mm", a.spike_mm);
  f("hair_probability", p.hair_probability);
  f("hair_coverage", p.hair.coverage);
  f("beard_probability", p.beard_probability);
  f("beard_amplitude_mm", p.beard_amplitude_mm);
  f("jitter_mm", p.jitter_mm);
  f("frontal_jitter_deg", p.frontal_jitter_deg);
  f("frontal2_deg", p.frontal2_deg);
  f("expression_pose_deg", p.expression_pose_deg);
  f("updown_deg", p.updown_deg);
  f("up_deg", p.up_deg);
  f("pose_spread_deg", p.pose_spread_deg);
  f("expression_strength", p.expression_strength);
  f("smile_strength", p.smile_strength);
  f("laugh_strength", p.laugh_strength);
  f("gesture_strength", p.gesture_strength);
  f("max_edge_mm", p.max_edge_mm);
  f("points_only", p.points_only);
  f("camera_frame", p.camera_frame);
  auto& h = p.head;
  f("head_scene", h.enabled);
  f("head_hair_probability", h.hair_probability);
  f("fringe_probability", h.fringe_probability);
  f("dark_hair_probability", h.dark_hair_probability);
  f("dark_clothes_probability", h.dark_clothes_probability);
  f("torso", h.torso);
  f("torso_height_mm", h.torso_height_mm);
  f("chair_probability", h.chair_probability);
  f("chair_half_width_mm", h.chair_half_width_mm);
  f("chair_rise_mm", h.chair_rise_mm);
  f("wall_probability", h.wall_probability);
  f("wall_min_mm", h.wall_min_mm);
  f("wall_max_mm", h.wall_max_mm);
  auto& d = p.depth;
  f("depth_camera", d.enabled);
  f("distance_min_mm", d.distance_min_mm);
  f("distance_max_mm", d.distance_max_mm);
  f("lateral_offset_mm", d.lateral_offset_mm);
  f("crop_width_px", d.crop_width_px);
  f("crop_height_px", d.crop_height_px);
  f("crop_down_mm", d.crop_down_mm);
  f("depth_noise_mm", d.noise_mm);
  f("depth_noise_exponent", d.noise_exponent);
  f("depth_step_mm", d.depth_step_mm);
  f("disparity_step", d.disparity_step);
  f("smoothing_px", d.smoothing_px);
  f("smoothing_edge_mm", d.smoothing_edge_mm);
  f("flying_probability", d.flying_probability);
  f("flying_jump_mm", d.flying_jump_mm);
  f("multipath_gain", d.multipath_gain);
  f("multipath_max_mm", d.multipath_max_mm);
  f("multipath_radius_px", d.multipath_radius_px);
  f("baseline_mm", d.baseline_mm);
  f("hair_dropout", d.hair_dropout);
  f("dark_hair_dropout", d.dark_hair_dropout);
  f("dark_clothes_dropout", d.dark_clothes_dropout);
}

}  // namespace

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
  bool found = false;
  std::string known;
  for_each_field(p, [&](const char* name, auto& field) {
    known += (known.empty() ? "" : ", ") + std::string(name);
    if (key != name) return;
    found = true;
    using T = std::remove_reference_t<decltype(field)>;
    if constexpr (std::is_same_v<T, bool>) {
      if (v != 0 && v != 1) {
        throw Error(ErrorKind::kUsage,
                    "preset override '" + assignment + "': " + key + " is a switch, 0 or 1");
      }
      field = v == 1;
    } else {
      field = static_cast<T>(v);
    }
  });
  if (!found) {
    throw Error(ErrorKind::kUsage,
                "preset override '" + assignment + "': unknown key (known: " + known + ")");
  }
}

nlohmann::json preset_json(const Preset& p) {
  const CameraSettings& c = p.camera;
  nlohmann::json j = {{"name", p.name},
                      {"camera",
                       {{"perspective", c.perspective},
                        {"pitch_mm", c.pitch_mm},
                        {"margin_mm", c.margin_mm},
                        {"fx", c.fx},
                        {"fy", c.fy},
                        {"cx", c.cx},
                        {"cy", c.cy},
                        {"width", c.width},
                        {"height", c.height}}}};
  for_each_field(p, [&](const char* name, const auto& field) { j[name] = field; });
  return j;
}

}  // namespace mpuface::synth
