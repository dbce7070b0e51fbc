// Internals of the landmark detector (detect.cpp): HK regions, nose-tip and eye-corner
// candidates, and the symmetry fallback. Positions are in the scan frame, mm.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "geometry/kdtree.hpp"
#include "landmarks/landmarks.hpp"

namespace mpuface::landmarks_detail {

// A connected region of samples of one HK type (samples closer than the link distance).
struct Region {
  std::vector<std::uint32_t> members;  // indices into the sample vector
  double area_mm2 = 0;                 // members x spacing^2
  double mean_k = 0;                   // mean Gaussian curvature (mm^-2)
};
std::vector<Region> hk_regions(const std::vector<SurfaceSample>& samples, HkClass type,
                               float link_mm, float spacing_mm);

// The scan's viewing direction: the mean of its normals (the sensor's side), unit.
Eigen::Vector3d forward_axis(const Scan& clean);

struct NoseCandidate {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double score = 0;  // protrusion along the forward axis (mm): higher is better
  double mass = 0;   // area x mean K of the L1 peak region (sr)
};
// mass / (mass + half): how much a region's total curvature counts as evidence.
inline double saturate(double mass, double half = 0.3) {
  return mass / (mass + half);
}
// Peak regions of L1, best first (by protrusion along `forward` and area x mean K), each
// refined to the most protruding convex elliptical L2 sample near it.
std::vector<NoseCandidate> nose_candidates(const std::vector<SurfaceSample>& coarse,
                                           const std::vector<SurfaceSample>& fine,
                                           const Eigen::Vector3d& forward,
                                           const LandmarkSettings& s);

struct EyePit {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double gauss = 0;  // largest K of the region (mm^-2)
  double mass = 0;   // area x mean K of the region's part in reach: its total curvature
                     // (the area of its normal image, in steradians)
};
// Pit points of L2 (one a pit region: the supported member nearest its K-weighted centre)
// within reach of `nose`. `supported[i]`: sample i has an input point within hole distance.
std::vector<EyePit> eye_pits(const std::vector<SurfaceSample>& fine,
                             const std::vector<char>& supported, const Eigen::Vector3d& nose,
                             const LandmarkSettings& s);

struct Triple {
  Eigen::Vector3d nose, right, left;
  double score = -1;  // < 0: none passed the checks
  double confidence = 0;
};
// The best (right, left) pair of pits for this nose tip that passes the geometric checks.
Triple best_triple(const NoseCandidate& nose, const std::vector<EyePit>& pits,
                   const Eigen::Vector3d& forward, const LandmarkSettings& s);

// The nose tip re-taken as the most protruding L2 point along the frame's z near the estimate.
Eigen::Vector3d refine_nose(const std::vector<SurfaceSample>& fine, const Eigen::Vector3d& nose,
                            const Eigen::Vector3d& out_of_face, float radius_mm);

// Fallback: nose tip by protrusion, then the sagittal plane by a coarse rotation search for
// bilateral symmetry. Fills `r` (method kFallback) or leaves it untouched and returns false.
bool symmetry_fallback(const std::vector<SurfaceSample>& fine, const Eigen::Vector3d& forward,
                       const LandmarkSettings& s, LandmarkResult& r);

}  // namespace mpuface::landmarks_detail
