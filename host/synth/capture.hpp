// One synthetic capture: a subject of the model, in one GavabDB category, through the scanner.
#pragma once

#include <cstdint>
#include <string>

#include <Eigen/Geometry>

#include "mpuface/manifest.hpp"
#include "mpuface/scan.hpp"
#include "synth/dataset.hpp"
#include "synth/face_model.hpp"

namespace mpuface::synth {

struct Capture {
  Scan scan;
  ManifestEntry entry;  // pose, expression weights and scan-space landmarks (nullopt = unseen)
  // The range image the scan was made from (depth-camera presets: the capture tool's window,
  // in the camera frame), and where the camera stood in the scan's frame (perspective only).
  RangeImage image;
  Eigen::Vector3f camera_position = Eigen::Vector3f::Zero();
};

// The head rotation of a pose (see the convention in dataset.hpp), about the origin.
Eigen::Matrix3f head_rotation(float yaw_deg, float pitch_deg, float roll_deg);

// Deterministic in (seed, subject, category), whatever the thread count. `subject` numbers from
// 1, as in cara<N>. Presets with the head scene or a depth camera go through capture_head.cpp.
Capture capture_scan(const FaceModel& model, const Preset& preset, std::uint64_t seed, int subject,
                     const std::string& category);

}  // namespace mpuface::synth
