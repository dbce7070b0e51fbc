// Depth cameras at a head's distance with the whole head scene in view, points only, probes in
// random head poses up to ~30 degrees; and gavabdb's laser scanner on whole heads. Each number
// is explained in docs/sensors.md, with the papers it follows and the calibration of kinect2
// against real Kinect v2 face captures.
#include "synth/camera_presets.hpp"

namespace mpuface::synth {

namespace {

// What the three depth cameras share: the head scene, points only, the probe poses (frontal1 the
// gallery near-frontal, frontal2 anywhere within +-30 degrees of yaw and pitch, looking up and
// down 25-35 degrees, expressions within +-10).
Preset depth_camera_base(const char* name) {
  Preset p;
  p.name = name;
  p.camera.perspective = true;
  p.head.enabled = true;
  p.depth.enabled = true;
  p.depth.crop_down_mm = 60;  // the capture tool's window: the whole head, neck, shoulders
  p.points_only = true;
  p.frontal_jitter_deg = 5;
  p.frontal2_deg = 30;
  p.updown_deg = 30;
  p.pose_spread_deg = 5;
  p.expression_pose_deg = 10;
  p.hair_probability = 0;  // the head scene's hair cap instead of the forehead band
  p.beard_probability = 0.15f;
  p.jitter_mm = 0.3f;
  p.max_edge_mm = 8.0f;
  // What is behind and on the subject, calibrated with kinect2 against real Kinect v2 captures
  // (docs/sensors.md): mostly a chair back beside the neck, a wall now and then.
  HeadSceneSettings& h = p.head;
  h.dark_hair_probability = 0.3f;
  h.dark_clothes_probability = 0.2f;
  h.chair_probability = 0.75f;
  h.chair_half_width_mm = 180;
  h.wall_probability = 0.1f;
  return p;
}

}  // namespace

// Kinect v1 (structured light, 640 x 480, fx 575.8): random error 1.425e-6 z^2 mm and depth
// resolution 2.85e-6 z^2 mm (z in mm; Khoshelham & Elberink 2012), the correlation window's
// smoothing, the projector's shadows 75 mm to the side, dropouts at grazing angles.
Preset kinect_preset() {
  Preset p = depth_camera_base("kinect");
  CameraSettings& c = p.camera;
  c.width = 640;
  c.height = 480;
  c.fx = c.fy = 575.8f;
  c.cx = 319.5f;
  c.cy = 239.5f;
  DepthCameraSettings& d = p.depth;
  d.distance_min_mm = 850;
  d.distance_max_mm = 1100;
  d.crop_width_px = 150;
  d.crop_height_px = 188;
  d.noise_mm = 1.425f;
  d.noise_exponent = 2;
  d.disparity_step = 2.85e-6f;
  d.smoothing_px = 1.5f;
  d.smoothing_edge_mm = 25;
  d.baseline_mm = 75;
  d.hair_dropout = 0.05f;
  d.dark_hair_dropout = 0.5f;
  d.dark_clothes_dropout = 0.3f;
  p.artefacts.grazing_cos = 0.3f;
  p.artefacts.grazing_dropout = 0.8f;
  p.artefacts.hole_blobs = 4;
  p.artefacts.hole_radius_mm = 4.0f;
  p.artefacts.eye_hole_probability = 0.2f;
  return p;
}

// Kinect v2 (time of flight, 512 x 424, fx 365.5): noise ~1-2 mm at 1 m growing slowly with the
// distance, flying pixels at silhouettes, multipath bias on concave parts, dark hair lost
// (Fankhauser et al. 2015; Sarbolandi et al. 2015), the SDK's smoothing, and the capture tool's
// 119 x 149 pixel window around the head with the depth in 4 mm steps (one byte kept).
Preset kinect2_preset() {
  Preset p = depth_camera_base("kinect2");
  CameraSettings& c = p.camera;
  c.width = 512;
  c.height = 424;
  c.fx = c.fy = 365.5f;
  c.cx = 255.5f;
  c.cy = 211.5f;
  DepthCameraSettings& d = p.depth;
  d.distance_min_mm = 680;
  d.distance_max_mm = 860;
  d.crop_width_px = 119;
  d.crop_height_px = 149;
  d.noise_mm = 1.6f;
  d.noise_exponent = 1;
  d.depth_step_mm = 4;
  d.smoothing_px = 0.8f;
  d.flying_probability = 0.5f;
  d.flying_jump_mm = 30;
  d.multipath_gain = 0.4f;
  d.multipath_max_mm = 4;
  d.multipath_radius_px = 6;
  d.hair_dropout = 0.1f;
  d.dark_hair_dropout = 0.6f;
  d.dark_clothes_dropout = 0.7f;
  p.artefacts.grazing_cos = 0.1f;
  p.artefacts.grazing_dropout = 0.5f;
  p.artefacts.hole_blobs = 1;
  p.artefacts.hole_radius_mm = 4.0f;
  return p;
}

// Active stereo like the RealSense D4xx (848 x 480, fx 425, baseline 50 mm): RMS error
// z^2 x subpixel / (f x baseline) with a subpixel of 0.08 (Keselman et al. 2017), 1 mm depth
// units, the stereo matcher's smoothing, the second imager's occlusion shadows, holes where the
// projected texture is lost (dark hair, random blobs).
Preset realsense_preset() {
  Preset p = depth_camera_base("realsense");
  CameraSettings& c = p.camera;
  c.width = 848;
  c.height = 480;
  c.fx = c.fy = 425.0f;
  c.cx = 423.5f;
  c.cy = 239.5f;
  DepthCameraSettings& d = p.depth;
  d.distance_min_mm = 600;
  d.distance_max_mm = 850;
  d.crop_width_px = 145;
  d.crop_height_px = 182;
  d.noise_mm = 1.0e6f * 0.08f / (425.0f * 50.0f);
  d.noise_exponent = 2;
  d.depth_step_mm = 1;
  d.smoothing_px = 1.5f;
  d.smoothing_edge_mm = 25;
  d.baseline_mm = 50;
  d.hair_dropout = 0.2f;
  d.dark_hair_dropout = 0.7f;
  d.dark_clothes_dropout = 0.4f;
  p.artefacts.grazing_cos = 0.25f;
  p.artefacts.grazing_dropout = 0.7f;
  p.artefacts.hole_blobs = 6;
  p.artefacts.hole_radius_mm = 5.0f;
  return p;
}

// gavabdb's laser digitizer (orthographic, its artefacts) at 1 mm on the whole head scene: ears,
// neck and shoulders in view, looking up and down 35-40 degrees (chin and neck in view), no
// background (out of the digitizer's range).
Preset gavabdb_head_preset(Preset p) {
  p.name = "gavabdb-head";
  p.camera.pitch_mm = 1.0f;
  p.head.enabled = true;
  p.head.chair_probability = 0;
  p.head.wall_probability = 0;
  p.head.torso_height_mm = 120;
  p.hair_probability = 0;  // the head scene's hair cap instead of the forehead band
  p.up_deg = 0;
  p.updown_deg = 37.5f;
  p.pose_spread_deg = 2.5f;
  return p;
}

}  // namespace mpuface::synth
