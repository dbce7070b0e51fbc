// Internals of the landmark detector (detect.cpp): HK regions, nose-tip and eye-corner
// candidates, and the symmetry fallback. Positions are in the scan frame, mm.
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "face/landmarks.hpp"
#include "geometry/kdtree.hpp"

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
// The prior of a nose candidate: peaks behind the most protruding one (`top`, mm) and peaks of
// little total curvature count less.
inline double nose_prior(const NoseCandidate& c, double top) {
  return std::exp(-(top - c.score) / 15.0) * saturate(c.mass);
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

// The seeds are sample_spacing_mm apart; this re-takes the tip among the scan's own points
// within nose_refine_mm of it, projected onto `fine_level`, as the most protruding along the
// frame's z (twice, the frame following the tip), then the K-weighted centre of the peak within
// nose_centroid_mm.
Eigen::Vector3d refine_tip_dense(const Implicit& fine_level, const Scan& clean, const KdTree& data,
                                 const FaceTriangle& t, const LandmarkSettings& s);

// Bilateral symmetry: the mean squared distance (capped at 25 mm^2) from the mirror images of
// `points` about the plane through `origin` with unit normal `normal` to the nearest of `tree`.
double symmetry_cost(const std::vector<Eigen::Vector3f>& points, const KdTree& tree,
                     const Eigen::Vector3d& origin, const Eigen::Vector3d& normal);

// A grid search for the sagittal plane's normal: rotations of x about `forward` (roll) and
// `up` (yaw) within +-span at `step` degrees around a start; keeps the cheapest seen.
struct SymmetrySearch {
  const std::vector<Eigen::Vector3f>& points;
  const KdTree& tree;
  Eigen::Vector3d origin, up, forward;
  double best_cost = 1e300;
  Eigen::Vector3d refine(const Eigen::Vector3d& x, double span_roll_deg, double span_yaw_deg,
                         double step_deg);
};

// The HK frame's x axis re-taken as the normal of the upper face's symmetry plane through the
// tip (thousands of points instead of two eye corners); y and z follow. Returns the new frame.
Eigen::Isometry3d refine_frame_by_symmetry(const std::vector<SurfaceSample>& fine,
                                           const std::vector<char>& supported,
                                           const Eigen::Isometry3d& to_canonical);

// Fallback: nose tip by protrusion, then the sagittal plane by a coarse rotation search for
// bilateral symmetry. Fills `r` (method kFallback), or returns false with `why` (no nose-like
// protrusion, or no plane leaves the face symmetric enough).
bool symmetry_fallback(const std::vector<SurfaceSample>& fine, const Eigen::Vector3d& forward,
                       const LandmarkSettings& s, LandmarkResult& r, std::string& why);

// A frame without eye corners of its own (the symmetry fallback's, the located mean face's):
// the inner eye corners are placeholders at fixed canonical coordinates (mm; an adult's inner
// canthi ~33 mm apart, 30 mm above and 30 mm behind the nose tip), marked not found.
void place_eye_placeholders(LandmarkResult& r);

}  // namespace mpuface::landmarks_detail
