// The steps of capture_scan (capture.cpp) shared with the head-scene capture (capture_head.cpp)
// and the pose and expression draws (capture_pose.cpp). Internal to the synth module.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "synth/capture.hpp"
#include "synth/random.hpp"

namespace mpuface::synth::detail {

// Streams of random numbers, one per purpose, so that changing one artefact leaves the others.
enum Purpose : std::uint64_t {
  kIdentity = 1,
  kExpression,
  kPose,
  kJitter,
  kHair,
  kBeard,
  kScan,
  kHead,    // the head scene: the subject's sizes, hair, chair
  kCamera,  // the depth camera's placement and the background
  kDepth,   // the depth camera's errors
};

struct Pose {
  float yaw = 0, pitch = 0, roll = 0;
};

std::uint64_t category_key(const std::string& category);
std::vector<float> expression_weights(const FaceModel& model, const std::string& category,
                                      float strength, Rng& rng);
// The per-category scale of the expression weights (the gavabdb calibration, docs/results.md).
float category_strength(const Preset& p, const std::string& category);
Pose category_pose(const Preset& p, const std::string& category, Rng& rng);

// What capture_scan drew before the scanner: the subject's face in this capture (model frame,
// with hair and beard in `scene`) and the head pose about the neck pivot.
struct PosedFace {
  std::vector<float> identity, expression;
  FaceMesh face;
  SceneMesh scene;
  Pose pose;
  Eigen::Matrix3f rotation = Eigen::Matrix3f::Identity();
  Eigen::Vector3f pivot = Eigen::Vector3f::Zero();
  Eigen::Vector3f place(const Eigen::Vector3f& v) const { return rotation * (v - pivot) + pivot; }
};

// A landmark is seen when a valid ray passes within `lateral` of it and hits within `depth` of
// it along the ray (`depth_along_ray`: the image's depths, or the hits before the sensor's
// errors): not in a hole, not behind hair or the nose, not turned away.
bool landmark_visible(const RangeImage& image, const std::vector<float>& depth_along_ray,
                      const Eigen::Vector3f& p, float lateral, float depth);

// capture_scan's path for presets with the head scene or a depth camera. With the head scene,
// the head turns about the neck's axis 20 mm below the chin (HeadScene::pivot).
Capture capture_head_scene(const FaceModel& model, const Preset& preset, std::uint64_t seed,
                           int subject, const std::string& category, PosedFace posed);

}  // namespace mpuface::synth::detail
