// "kdtree-centroid", the naive peer: what a user of a point-cloud library (Open3D's
// registration_icp with TransformationEstimationPointToPlane) runs on two face captures, with no
// landmarks and no canonical frame. Each raw scan is cut to the points within 120 mm of its
// point nearest the camera (largest z: the scanners look along -z), voxel-downsampled to 2.5 mm
// (one centroid a voxel) and given normals where it has none; the probe's centroid is moved onto
// the gallery scan's (identity rotation), then point-to-plane ICP (Chen & Medioni 1992) with
// kd-tree nearest neighbours and a fixed maximum correspondence distance (Euclidean, as Open3D's
// max_correspondence_distance) runs 30 iterations. It ranks by the inlier RMSE (lower is better).
//
// Both sides go through prepare_centroid_scan first: the matcher table's row names it
// (MatcherInfo::prepare_raw), and `mpuface eval` / `mpuface bench` apply it to the raw captures
// of the probes and of the gallery scans before matching, as the other matchers' probes go
// through prepare_probe.
#pragma once

#include <cstddef>
#include <memory>
#include <string>

#include "match/matcher.hpp"
#include "mpuface/scan.hpp"

namespace mpuface {

struct CentroidSettings {
  float crop_radius_mm = 120.0f;  // keep the points within this of the point of largest z
  float voxel_mm = 2.5f;          // voxel grid edge; one centroid (and mean normal) a voxel
  // Open3D's max_correspondence_distance: a nearest neighbour further than this (Euclidean) is
  // no correspondence. Users pass ~10 mm for faces in millimetres, or 1.5-2 voxels as Open3D's
  // registration tutorials do. On three 10-subject synthetic sets of the built-in face (gavabdb
  // seeds 1 and 2, kinect head scene seed 1; 240 probes) 5, 10 and 20 mm gave rank-1 61.7 %,
  // 60.0 % and 60.0 %, a few probes apart (10 mm was ahead on the kinect set alone): 5 mm (2
  // voxels) is not worse than what users pass, and the peer gets it.
  double max_correspondence_mm = 5.0;
  int iterations = 30;           // ICP iterations at most (Open3D's max_iteration default)
  std::size_t min_points = 100;  // fewer after the cut and the grid: Error(kParse)
};

// The cut, the voxel grid and the normals (kept as the mean of the voxel's normals when the
// scan has one a point, else PCA over 16 neighbours oriented towards +z, geometry/preprocess).
// Output points are ordered by voxel index, so the result is deterministic. Error(kParse) naming
// `name` for an empty scan or fewer than settings.min_points points left.
Scan prepare_centroid_scan(const Scan& raw, const std::string& name,
                           const CentroidSettings& settings = {});

// The matcher. prepare() and match() take scans as prepare_centroid_scan gives them (both
// with at least min_points points and one normal a point: Error(kParse) otherwise). The initial
// pose of match() is applied before the centroid step. MatchResult: inlier_fraction is Open3D's
// fitness (the share of probe points with a correspondence), mse_mm2 the squared inlier RMSE of
// the Euclidean distances, and score = 1 / (1 + mse / 1 mm^2), which orders matches as the inlier
// RMSE does (lower RMSE, higher score) in the (0, 1] range the harness expects.
std::unique_ptr<Matcher> make_kdtree_centroid_matcher(const CentroidSettings& settings = {});

}  // namespace mpuface
