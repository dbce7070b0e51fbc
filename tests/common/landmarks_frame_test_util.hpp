// Shared by the frame-refinement tests (landmarks_frame_refine_test.cpp,
// landmarks_frame_check_test.cpp): built-in captures of seed 3 with the gavabdb preset as it was
// before its calibration, and frame comparisons.
#pragma once

#include <string>

#include <Eigen/Geometry>

#include "face/frame.hpp"
#include "synth/capture.hpp"
#include "synth/dataset.hpp"
#include "synth/face_model.hpp"

namespace mpuface::frame_test {

inline const synth::FaceModel& builtin_model() {
  static const synth::FaceModel m = synth::subdivide(synth::builtin_face_model());
  return m;
}

// The gavabdb preset before its calibration (poses +-35 deg, spread 3 deg, full expressions),
// spelled out so that recalibrating the preset does not move these measurements.
inline synth::Preset test_preset() {
  synth::Preset p;  // the defaults: frontal jitter 5 deg, up/down 35 deg, spread 3 deg
  p.name = "frame-refine-test";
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
  return p;
}

// Seed 3, as `mpuface synth --seed 3` wrote cara<subject>_<category> with that preset.
inline synth::Capture capture(int subject, const std::string& category) {
  return synth::capture_scan(builtin_model(), test_preset(), 3, subject, category);
}

// The frame of the capture's true landmarks (scan space), by the same frame function.
inline Eigen::Isometry3d truth_frame(const synth::Capture& c) {
  const auto at = [&](const char* n) { return c.entry.landmarks.at(n).value().cast<double>(); };
  return canonical_transform({at("nose_tip"), at("right_eye_inner"), at("left_eye_inner")});
}

inline double angle_between(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return rotation_angle_deg(a.linear() * b.linear().transpose());
}

}  // namespace mpuface::frame_test
