// The scan's sensor measured on the scan (measure_scan, host/face/scan_quality.cpp) against
// surfaces of known pitch, depth step and noise, and the face thresholds that follow it
// (adapt_face_settings, host/face/face_settings.hpp): the defaults for a clean scan, every
// sensor-dependent threshold raised for a depth camera, by the documented formulas.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "face/face_settings.hpp"
#include "face/scan_quality.hpp"

namespace mpuface {
namespace {

// An n x n grid of pitch h in x/y, z = f(x, y) (+ N(0, sigma) noise), then z rounded to
// multiples of `step` when step > 0.
template <class F>
Scan quality_grid(int n, float h, F&& f, float sigma = 0, float step = 0, unsigned seed = 1) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> noise(0.0f, sigma > 0 ? sigma : 1.0f);
  Scan s;
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      const float x = static_cast<float>(i) * h, y = static_cast<float>(j) * h;
      float z = f(x, y) + (sigma > 0 ? noise(rng) : 0.0f);
      if (step > 0) z = step * std::round(z / step);
      s.points.emplace_back(x, y, z);
    }
  }
  return s;
}

float flat_z(float, float) {
  return 0.0f;
}

TEST(FaceScanQuality, RegularPlaneGivesItsPitchNoNoiseNoStep) {
  for (const float pitch : {0.5f, 0.8f, 2.5f}) {
    SCOPED_TRACE(pitch);
    const ScanQuality q = measure_scan(quality_grid(70, pitch, flat_z));
    EXPECT_EQ(q.points, 4900u);
    EXPECT_NEAR(q.spacing_mm, pitch, 0.01 * pitch);
    EXPECT_LT(q.noise_mm, 1e-4);
    EXPECT_EQ(q.depth_step_mm, 0.0);  // one depth only: not quantised
  }
  // Tilted about both axes with slopes that give every point its own depth: continuous.
  const ScanQuality tilted =
      measure_scan(quality_grid(70, 1.0f, [](float x, float y) { return 0.37f * x + 0.23f * y; }));
  EXPECT_NEAR(tilted.spacing_mm, std::sqrt(1.0 + 0.23 * 0.23), 0.01);  // along y, on the plane
  EXPECT_LT(tilted.noise_mm, 1e-3);
  EXPECT_EQ(tilted.depth_step_mm, 0.0);
}

TEST(FaceScanQuality, TiltedPlaneQuantisedTo4mmGivesTheStep) {
  // z = 0.5 x over 0-99 mm, kept in 4 mm steps: 13 depths, 4 mm apart.
  const Scan s = quality_grid(
      100, 1.0f, [](float x, float) { return 0.5f * x; }, 0, 4.0f);
  const ScanQuality q = measure_scan(s);
  EXPECT_NEAR(q.depth_step_mm, 4.0, 1e-6);
  EXPECT_NEAR(q.spacing_mm, 1.0, 0.01);  // the neighbours in y share a depth
  // With noise before the rounding (a sensor's dither), still 4 mm steps.
  const ScanQuality noisy = measure_scan(quality_grid(
      100, 1.0f, [](float x, float) { return 0.5f * x; }, 1.0f, 4.0f, 9));
  EXPECT_NEAR(noisy.depth_step_mm, 4.0, 1e-6);
}

// N(0, sigma) in z on a plane: the least-squares plane of 12 points (3 parameters) leaves an
// expected mean squared residual of sigma^2 (12 - 3) / 12.
TEST(FaceScanQuality, GaussianNoiseOnAPlaneGivesTheExpectedPlaneResidual) {
  for (const float sigma : {0.1f, 0.25f, 0.5f}) {
    SCOPED_TRACE(sigma);
    const ScanQuality q = measure_scan(quality_grid(80, 2.0f, flat_z, sigma, 0, 17));
    const double expected = sigma * std::sqrt(9.0 / 12.0);
    std::printf("[ quality  ] sigma %.2f: noise %.3f mm (expected %.3f), spacing %.3f\n", sigma,
                q.noise_mm, expected, q.spacing_mm);
    EXPECT_NEAR(q.noise_mm, expected, 0.25 * expected);
    EXPECT_NEAR(q.spacing_mm, 2.0, 0.1);
  }
}

// Continuous depth is no depth step: a dense scan over a shallow depth range has few distinct
// micrometres (6,400 points within +-0.75 mm), and the gaps of the noise's sparse tails
// (measured 0.054 mm on this plane, 0.080 on a face in a room) must not pass for a step.
TEST(FaceScanQuality, ContinuousNoiseIsNoDepthStep) {
  for (const float sigma : {0.1f, 0.25f, 0.5f}) {
    SCOPED_TRACE(sigma);
    EXPECT_EQ(measure_scan(quality_grid(80, 2.0f, flat_z, sigma, 0, 17)).depth_step_mm, 0.0);
  }
}

TEST(FaceScanQuality, TinyScansGiveZeros) {
  for (const int n : {0, 1, 5, 12}) {
    SCOPED_TRACE(n);
    Scan s;
    for (int i = 0; i < n; ++i) s.points.emplace_back(float(i), float(i % 3), 0.1f * float(i));
    const ScanQuality q = measure_scan(s);
    EXPECT_EQ(q.points, static_cast<std::size_t>(n));
    EXPECT_EQ(q.spacing_mm, 0.0);
    EXPECT_EQ(q.depth_step_mm, 0.0);
    EXPECT_EQ(q.noise_mm, 0.0);
  }
  // 13 points are measured.
  Scan thirteen;
  for (int i = 0; i < 13; ++i) thirteen.points.emplace_back(float(i % 4), float(i / 4), 0.0f);
  EXPECT_NEAR(measure_scan(thirteen).spacing_mm, 1.0, 1e-6);
}

TEST(FaceScanQuality, LargeScansAreSampledDeterministically) {
  const Scan s = quality_grid(200, 1.0f, flat_z, 0.3f, 0, 5);  // 40,000 points: every 20th
  const ScanQuality a = measure_scan(s), b = measure_scan(s);
  EXPECT_EQ(a.points, 40000u);
  EXPECT_EQ(a.spacing_mm, b.spacing_mm);
  EXPECT_EQ(a.noise_mm, b.noise_mm);
  EXPECT_EQ(a.depth_step_mm, b.depth_step_mm);
  EXPECT_NEAR(a.noise_mm, 0.3 * std::sqrt(9.0 / 12.0), 0.25 * 0.3 * std::sqrt(9.0 / 12.0));
}

// Every threshold adapt_face_settings may change, compared one by one.
void expect_same_thresholds(const FaceSettings& a, const FaceSettings& b) {
  EXPECT_EQ(a.normals.k, b.normals.k);
  EXPECT_EQ(a.smooth, b.smooth);
  EXPECT_EQ(a.smoothing.k, b.smoothing.k);
  EXPECT_EQ(a.smoothing.passes, b.smoothing.passes);
  EXPECT_EQ(a.spikes.max_offset_mm, b.spikes.max_offset_mm);
  EXPECT_EQ(a.spikes.k, b.spikes.k);
  EXPECT_EQ(a.mpu.epsilon_mm, b.mpu.epsilon_mm);
  EXPECT_EQ(a.mpu.max_level, b.mpu.max_level);
  EXPECT_EQ(a.landmarks.sample_spacing_mm, b.landmarks.sample_spacing_mm);
  EXPECT_EQ(a.landmarks.hole_distance_mm, b.landmarks.hole_distance_mm);
  EXPECT_EQ(a.landmarks.eye_snap_mm, b.landmarks.eye_snap_mm);
  EXPECT_EQ(a.landmarks.fallback_max_asymmetry_mm, b.landmarks.fallback_max_asymmetry_mm);
  EXPECT_EQ(a.landmarks.fallback_min_protrusion_mm, b.landmarks.fallback_min_protrusion_mm);
  EXPECT_EQ(a.frame_tolerance_mm, b.frame_tolerance_mm);
  EXPECT_EQ(a.outliers.k, b.outliers.k);
  EXPECT_EQ(a.outliers.std_ratio, b.outliers.std_ratio);
  EXPECT_EQ(a.min_points, b.min_points);
  EXPECT_EQ(a.locate.enabled, b.locate.enabled);
  EXPECT_EQ(a.smooth_above_noise_mm, b.smooth_above_noise_mm);
}

ScanQuality quality_of(double spacing, double noise, double step) {
  ScanQuality q;
  q.points = 50000;
  q.spacing_mm = spacing;
  q.noise_mm = noise;
  q.depth_step_mm = step;
  return q;
}

TEST(FaceAdaptSettings, CleanScanKeepsEveryDefault) {
  const FaceSettings defaults;
  const FaceSettings s = adapt_face_settings(defaults, quality_of(0.8, 0.1, 0.0));
  expect_same_thresholds(s, defaults);
  EXPECT_FALSE(s.smooth);
  // A zero quality (a scan too small to measure) changes nothing either.
  expect_same_thresholds(adapt_face_settings(defaults, ScanQuality{}), defaults);
}

// spacing 2.3 mm, noise 1.0 mm, depth in 4 mm steps: each threshold by its formula
// (scan_quality.cpp), all of them above the defaults.
TEST(FaceAdaptSettings, DepthCameraRaisesEachThreshold) {
  const FaceSettings d;
  const FaceSettings s = adapt_face_settings(d, quality_of(2.3, 1.0, 4.0));
  EXPECT_EQ(s.normals.k, 40);  // 40 x noise, capped at 40
  EXPECT_TRUE(s.smooth);       // noise 1.0 > smooth_above_noise_mm 0.5
  EXPECT_EQ(s.smoothing.k, 40);
  EXPECT_FLOAT_EQ(s.spikes.max_offset_mm, 3.0f * 1.0f + 4.0f);
  EXPECT_DOUBLE_EQ(s.mpu.epsilon_mm, 0.7);
  EXPECT_FLOAT_EQ(s.landmarks.sample_spacing_mm, 2.3f);
  EXPECT_FLOAT_EQ(s.landmarks.hole_distance_mm, 1.5f * 2.3f + 4.0f);
  EXPECT_FLOAT_EQ(s.landmarks.eye_snap_mm, 2.0f * 2.3f);
  EXPECT_FLOAT_EQ(s.landmarks.fallback_max_asymmetry_mm, 1.5f + 2.0f + 1.0f);
  EXPECT_DOUBLE_EQ(s.frame_tolerance_mm, 2.0 + 2.0);

  EXPECT_GT(s.normals.k, d.normals.k);
  EXPECT_GT(s.smoothing.k, d.smoothing.k);
  EXPECT_GT(s.spikes.max_offset_mm, d.spikes.max_offset_mm);
  EXPECT_GT(s.mpu.epsilon_mm, d.mpu.epsilon_mm);
  EXPECT_GT(s.landmarks.sample_spacing_mm, d.landmarks.sample_spacing_mm);
  EXPECT_GT(s.landmarks.hole_distance_mm, d.landmarks.hole_distance_mm);
  EXPECT_GT(s.landmarks.eye_snap_mm, d.landmarks.eye_snap_mm);
  EXPECT_GT(s.landmarks.fallback_max_asymmetry_mm, d.landmarks.fallback_max_asymmetry_mm);
  EXPECT_GT(s.frame_tolerance_mm, d.frame_tolerance_mm);
  // The one lower bound among them, the fallback's minimum protrusion, is relaxed by the step
  // (the protrusion is read in steps), not below 6 mm: 10 - 4 = 6.
  EXPECT_FLOAT_EQ(s.landmarks.fallback_min_protrusion_mm, 6.0f);
  // What the sensor does not touch stays.
  EXPECT_EQ(s.outliers.k, d.outliers.k);
  EXPECT_EQ(s.outliers.std_ratio, d.outliers.std_ratio);
  EXPECT_EQ(s.spikes.k, d.spikes.k);
  EXPECT_EQ(s.mpu.max_level, d.mpu.max_level);
  EXPECT_EQ(s.min_points, d.min_points);
  EXPECT_EQ(s.smoothing.passes, d.smoothing.passes);
}

// Over a sweep of qualities, no threshold ever drops below the given settings' (nor the minimum
// protrusion below min(given, 6 mm) or above the given), and settings stricter than the
// defaults are kept where the scan needs less.
TEST(FaceAdaptSettings, NeverLowersBelowTheGivenSettings) {
  FaceSettings given;
  given.normals.k = 30;
  given.spikes.max_offset_mm = 9.0f;
  given.mpu.epsilon_mm = 1.5;
  given.landmarks.hole_distance_mm = 12.0f;
  given.landmarks.sample_spacing_mm = 3.0f;
  given.frame_tolerance_mm = 6.0;
  const FaceSettings kept = adapt_face_settings(given, quality_of(2.3, 1.0, 4.0));
  EXPECT_EQ(kept.normals.k, 40);
  EXPECT_EQ(kept.spikes.max_offset_mm, 9.0f);
  EXPECT_EQ(kept.mpu.epsilon_mm, 1.5);
  EXPECT_EQ(kept.landmarks.hole_distance_mm, 12.0f);
  EXPECT_EQ(kept.landmarks.sample_spacing_mm, 3.0f);
  EXPECT_EQ(kept.frame_tolerance_mm, 6.0);

  const FaceSettings d;
  for (const double spacing : {0.0, 0.4, 1.0, 2.0, 3.5}) {
    for (const double noise : {0.0, 0.2, 0.45, 0.6, 1.2, 2.5}) {
      for (const double step : {0.0, 1.0, 2.0, 4.0, 8.0}) {
        SCOPED_TRACE(::testing::Message() << spacing << " " << noise << " " << step);
        const FaceSettings s = adapt_face_settings(d, quality_of(spacing, noise, step));
        EXPECT_GE(s.normals.k, d.normals.k);
        EXPECT_LE(s.normals.k, 40);
        EXPECT_GE(s.smoothing.k, d.smoothing.k);
        // Smoothing follows the noise and the depth steps' rounding (RMS step / sqrt(12)).
        EXPECT_EQ(s.smooth, noise > d.smooth_above_noise_mm ||
                                step / std::sqrt(12.0) > d.smooth_above_noise_mm);
        EXPECT_GE(s.spikes.max_offset_mm, d.spikes.max_offset_mm);
        EXPECT_GE(s.mpu.epsilon_mm, d.mpu.epsilon_mm);
        EXPECT_GE(s.landmarks.sample_spacing_mm, d.landmarks.sample_spacing_mm);
        EXPECT_GE(s.landmarks.hole_distance_mm, d.landmarks.hole_distance_mm);
        EXPECT_GE(s.landmarks.eye_snap_mm, d.landmarks.eye_snap_mm);
        EXPECT_GE(s.landmarks.fallback_max_asymmetry_mm, d.landmarks.fallback_max_asymmetry_mm);
        EXPECT_GE(s.frame_tolerance_mm, d.frame_tolerance_mm);
        EXPECT_LE(s.landmarks.fallback_min_protrusion_mm, d.landmarks.fallback_min_protrusion_mm);
        EXPECT_GE(s.landmarks.fallback_min_protrusion_mm, 6.0f);
      }
    }
  }
}

// Adapting is done once: the adapted settings say so, and adapting them again (to any scan)
// keeps them, so that the limits lowered by a depth step (the fallback's protrusion) are not
// lowered twice. Settings told not to adapt are kept as they are.
TEST(FaceAdaptSettings, AdaptingTwiceIsAdaptingOnce) {
  const FaceSettings defaults;
  const FaceSettings once = adapt_face_settings(defaults, quality_of(2.3, 1.0, 4.0));
  EXPECT_FALSE(once.adapt_to_scan);
  EXPECT_LT(once.landmarks.fallback_min_protrusion_mm,
            defaults.landmarks.fallback_min_protrusion_mm);
  const FaceSettings twice = adapt_face_settings(once, quality_of(2.3, 1.0, 4.0));
  expect_same_thresholds(twice, once);
  EXPECT_EQ(twice.landmarks.fallback_min_protrusion_mm, once.landmarks.fallback_min_protrusion_mm);
  expect_same_thresholds(adapt_face_settings(once, quality_of(3.0, 2.0, 8.0)), once);
  FaceSettings fixed_settings;
  fixed_settings.adapt_to_scan = false;
  expect_same_thresholds(adapt_face_settings(fixed_settings, quality_of(2.3, 1.0, 4.0)),
                         fixed_settings);
}

}  // namespace
}  // namespace mpuface
