// The ICP loop every matcher shares: Hu & Liu's adaptive ICP (Sect. 2.3) with Ben
// Amor's trimming, as one algorithm with a pluggable correspondence step. Each matcher (the
// SDF-based adaptive one, the kd-tree and Embree baselines) supplies only "where does this probe
// point land on the template", so trimming, the tolerance schedule, the point-to-plane solve,
// stopping and the result are the same for all of them.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace mpuface {

enum class CorrespondenceNormal : std::uint8_t {
  kSdfGradient,  // n = grad f / |grad f| at p (the template's own normal)
  kProbeNormal,  // n = the probe point's normal (the paper's choice, eq. 6)
};

// The expression-robust weighting of a probe point by its height y in the canonical frame (a
// soft upper-face crop): w(y) = clamp((y - low_mm) / (high_mm - low_mm), min_weight, 1). With
// the defaults the brows (45 mm above the nose tip) and everything above count 1, the nose tip
// 0.36, and the nose base and the cheeks beside it (from 14.5 mm below the tip), which smiles,
// laughs and sneers move most, 0.15. Faltemier, Bowyer & Flynn (TIFS 2008) and Mian et al.
// (PAMI 2007) find the eyes-forehead and nose-bridge regions the most expression-invariant;
// the region study in docs/results.md measured the same on our crops. Only meaningful for
// probes in the canonical frame (the face search and the naive peer's raw captures turn it off).
struct HeightWeighting {
  bool score = true;         // the score's inlier fraction and MSE are weighted (score.hpp)
  bool alignment = true;     // the point-to-plane equations are weighted too, once the
                             // tolerance schedule has ended (the coarse steps keep the basin)
  double low_mm = -25.0;     // mm: w reaches 0 here (and stays min_weight below ...
  double high_mm = 45.0;     // mm: ... and reaches 1 here
  double min_weight = 0.15;  // the lowest weight (0 would drop the nose base from the score)
  // The weight of a probe point at canonical height y (mm); 1 when neither use is on.
  double at(double y) const;
};
// "off", "score" or "full" (score and alignment): the names of --weighting.
const char* weighting_name(const HeightWeighting& w);
// The uses of a --weighting name on `base` (its ramp kept); Error(kUsage) for another name.
HeightWeighting weighting_from_name(const std::string& name, HeightWeighting base = {});

struct IcpSettings {
  int max_iterations = 30;
  // Ben Amor's tolerance T: a point whose |distance| exceeds T is rejected. T starts at
  // tolerance_start_mm and shrinks geometrically to tolerance_end_mm over schedule_iterations.
  double tolerance_start_mm = 10.0;
  double tolerance_end_mm = 2.0;
  int schedule_iterations = 10;
  double min_translation_mm = 1e-3;  // stop once an update moves less than this ...
  double min_rotation_rad = 1e-5;    // ... and turns less than this (after the schedule ends)
  std::size_t min_inliers = 6;       // fewer: the update is skipped and the loop stops
  CorrespondenceNormal normal = CorrespondenceNormal::kSdfGradient;
  int histogram_bins = 20;  // deviation histogram over [0, histogram_max_mm]
  double histogram_max_mm = 2.0;
  HeightWeighting weighting;
};

// What a correspondence step returns for one transformed probe point p.
struct Correspondence {
  Eigen::Vector3d target = Eigen::Vector3d::Zero();  // y, on the template surface
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();  // unit normal at y (point-to-plane)
  double distance = 0;                               // signed distance of p (mm)
  bool valid = false;                                // false: no surface found (rejected)
};

// p: the probe point after the current pose; n: its normal after the current pose.
using CorrespondenceFn =
    std::function<Correspondence(const Eigen::Vector3d& p, const Eigen::Vector3d& n)>;

struct MatchResult {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  // probe frame -> template frame
  int iterations = 0;
  bool converged = false;
  std::size_t inliers = 0;        // at the final pose and final tolerance
  double inlier_fraction = 0;     // inliers / probe points
  double mse_mm2 = 0;             // mean squared distance over the inliers
  double mean_mm = 0, sd_mm = 0;  // of |distance| over the inliers (Ben Amor Sect. 4)
  // The same fraction and MSE with each point weighted by IcpSettings::weighting (equal to the
  // plain ones when weighting.score is off); the score uses these.
  double weighted_fraction = 0;
  double weighted_mse_mm2 = 0;
  std::vector<std::uint32_t> histogram;  // counts of |distance| per bin (inliers)
  double score = 0;                      // higher = more similar; see registration/score.hpp
};

}  // namespace mpuface

namespace mpuface {

// Ben Amor's tolerance T_k (mm) of iteration k (0-based): geometric from tolerance_start_mm to
// tolerance_end_mm over schedule_iterations, then tolerance_end_mm. Shared with the OpenCL
// matcher, which computes the schedule on the host.
double tolerance_at(const IcpSettings& settings, int k);

// Runs the loop from `initial` (probe frame -> template frame). Per iteration: transform the
// points, ask `correspond` (called concurrently from OpenMP threads: it must be thread-safe),
// reject |distance| > T or invalid, accumulate the 6x6 point-to-plane normal equations in fixed
// blocks summed in a fixed order (the result does not depend on the thread count), solve, and
// compose the update. `normals` may be empty when correspondences do not need them.
MatchResult run_icp(const std::vector<Eigen::Vector3f>& points,
                    const std::vector<Eigen::Vector3f>& normals, const CorrespondenceFn& correspond,
                    const Eigen::Isometry3d& initial, const IcpSettings& settings = {});

}  // namespace mpuface
