// Depth cameras (Kinect v1 structured light, Kinect v2 time of flight, RealSense-like active
// stereo): where the camera stands and what its capture tool keeps, and the sensor's errors on
// a perspective range image cast from the camera at the origin looking along -z (camera frame:
// +z towards the camera). Papers: Khoshelham & Elberink 2012 (Kinect v1 error), Fankhauser et
// al. 2015 and Sarbolandi et al. 2015 (Kinect v2 time of flight), Keselman et al. 2017 (Intel
// RealSense stereo). docs/sensors.md describes each preset.
#pragma once

#include <cstdint>

#include "synth/scanner.hpp"

namespace mpuface::synth {

struct DepthCameraSettings {
  bool enabled = false;  // false: the scanner of CameraSettings alone (gavabdb, clean)
  // Where the head is: the nose tip distance_min_mm..distance_max_mm in front of the camera
  // (uniform per capture), off the optical axis by up to lateral_offset_mm in x and y.
  float distance_min_mm = 680, distance_max_mm = 860;
  float lateral_offset_mm = 40;
  // The capture tool's window around the head (pixels; 0 = the whole sensor), centred
  // crop_down_mm below the head's centre.
  int crop_width_px = 0, crop_height_px = 0;
  float crop_down_mm = 40;
  // Random depth error (1 sd, mm) at 1 m, growing as (z / 1 m)^noise_exponent.
  float noise_mm = 0, noise_exponent = 0;
  // Quantisation of the depth z: uniform steps (mm; 0 = none), and steps growing as
  // disparity_step * z^2 (1/mm; 0 = none), as a disparity quantised to fixed steps gives.
  float depth_step_mm = 0, disparity_step = 0;
  // Lateral smoothing (the correlation window, the sensor's filters): Gaussian of this sigma
  // (pixels; 0 = none) over the neighbours within smoothing_edge_mm in depth.
  float smoothing_px = 0, smoothing_edge_mm = 20;
  // Flying pixels: a pixel next to a depth jump over flying_jump_mm measures a mix of the near
  // and far surfaces with this probability (time of flight: mixed pixels).
  float flying_probability = 0, flying_jump_mm = 30;
  // Multipath: depth too long by gain x the concavity (how far the pixel lies behind the mean
  // of its neighbourhood of multipath_radius_px), up to multipath_max_mm.
  float multipath_gain = 0, multipath_max_mm = 0, multipath_radius_px = 6;
  // Occlusion shadows: points the projector (structured light) or the second imager (stereo)
  // at +baseline_mm along x does not see are lost (0 = none).
  float baseline_mm = 0;
  // Share of samples lost on dark hair and dark clothes (subjects drawn by the head scene), and
  // on any hair.
  float dark_hair_dropout = 0, dark_clothes_dropout = 0, hair_dropout = 0;
};

// The surfaces of this subject that the camera hardly sees.
struct DarkSurfaces {
  bool hair = false, clothes = false;
};

// The geometric errors, on the hits as cast (before the scanner's dropouts and holes): multipath,
// lateral smoothing, flying pixels, occlusion shadows (casting `scene`, in the camera frame),
// dark surfaces. Deterministic for a seed, whatever the thread count.
void apply_depth_geometry(RangeImage& image, const SceneMesh& scene,
                          const DepthCameraSettings& settings, DarkSurfaces dark,
                          std::uint64_t seed);

// The random error and the quantisation, last: the depth z of every valid pixel becomes
// z + noise, quantised.
void apply_depth_noise(RangeImage& image, const DepthCameraSettings& settings, std::uint64_t seed);

// The depth z (mm, > 0) of pixel i of an image cast from the origin, and back.
inline float pixel_z(const RangeImage& image, std::size_t i) {
  return -image.depth[i] * image.direction[i].z();
}

}  // namespace mpuface::synth
