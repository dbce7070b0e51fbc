// Landmark detection measured against a dataset's truth: every scan of a manifest is
// cleaned as for enrollment, its landmarks located on the coarse MPU levels, and the nose tip and
// inner eye corners compared with the manifest's true positions. Per category: the gross-failure
// rate, the fallback count, the time per scan and the median / 95th percentile error of each
// landmark, so that a change to the detector shows where it helps and where it hurts.
#pragma once

#include <array>
#include <cstddef>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "face/landmarks.hpp"
#include "face/prepare_face.hpp"
#include "mpuface/manifest.hpp"

namespace mpuface {

// The landmarks measured, in this order everywhere below (manifest column names).
inline constexpr std::array<const char*, 3> kEvalLandmarks = {"nose_tip", "right_eye_inner",
                                                              "left_eye_inner"};

struct LandmarkEvalSettings {
  LandmarkSettings landmarks;
  FaceSettings face;       // clean_scan's checks and cleaning; face.mpu for the coarse fit
  float gross_mm = 10.0f;  // a measured error above this makes the scan a gross failure
  int threads = 0;         // OpenMP threads over scans; 0 = the OpenMP default
  std::vector<std::string> categories;  // rows to evaluate; empty = all
};

struct ScanLandmarkRecord {
  std::string path;  // as in the manifest (relative to its folder)
  std::string subject, category;
  LandmarkMethod method = LandmarkMethod::kNone;
  double confidence = 0;
  // Detected vs true position (mm), in kEvalLandmarks order; nullopt where not measured: the
  // truth is unseen (or absent), or the detector gave no position for it.
  std::array<std::optional<double>, 3> error_mm;
  bool gross = false;  // method none, or a measured error above gross_mm
  std::string reason;  // the detector's reason, or why the scan could not be cleaned or fitted
  double ms = 0;       // wall time of clean_scan + locate_landmarks
};

struct ErrorStats {
  std::size_t count = 0;                         // measured errors
  double median_mm = 0, p95_mm = 0, max_mm = 0;  // NaN when count is 0
};

struct CategoryLandmarkStats {
  std::string category;  // "all" for the summary over every evaluated scan
  std::size_t scans = 0, gross_failures = 0;
  std::size_t fallbacks = 0;            // method fallback
  std::size_t failed = 0;               // method none (also counted as gross failures)
  double gross_failure_rate = 0;        // gross_failures / scans (0 without scans)
  double ms_per_scan = 0;               // mean
  std::array<ErrorStats, 3> landmarks;  // kEvalLandmarks order
};

struct LandmarkEvalReport {
  std::filesystem::path manifest;
  std::vector<CategoryLandmarkStats> categories;  // in order of first appearance in the manifest
  CategoryLandmarkStats all;
  std::vector<ScanLandmarkRecord> scans;  // manifest order, whatever the thread count
  double seconds = 0;                     // wall time of the whole evaluation
};

using LandmarkEvalProgress = std::function<void(std::size_t done, std::size_t total)>;

// DATASET may be a folder holding manifest.csv or the manifest file itself.
std::filesystem::path resolve_manifest(const std::filesystem::path& dataset);

// Evaluates every row of the manifest (settings.categories: only those; a category with no rows
// is Error(kUsage)). A scan file that cannot be read or parsed stops it with that Error (naming
// the file); a scan that clean_scan or the fit rejects counts as a failure with that reason.
// `progress` is called from one thread at a time: once with done = 0 when the total is known,
// then after each scan.
LandmarkEvalReport evaluate_landmarks(const std::filesystem::path& manifest_path,
                                      const LandmarkEvalSettings& settings = {},
                                      const LandmarkEvalProgress& progress = {});

// The measurement of one scan against its manifest row (no file access): errors, gross flag.
ScanLandmarkRecord score_landmarks(const ManifestEntry& truth, const LandmarkResult& detected,
                                   float gross_mm);

// The statistics of a set of scan records (any subset of a report's scans).
CategoryLandmarkStats summarize_landmarks(const std::string& category,
                                          const std::vector<const ScanLandmarkRecord*>& scans);

// Linear interpolation between closest ranks (as numpy's default): percentile(v, 50) is the
// median. Quiet NaN for an empty vector. `percent` in [0, 100].
double percentile(std::vector<double> values, double percent);
inline double median(std::vector<double> values) {
  return percentile(std::move(values), 50.0);
}

}  // namespace mpuface
