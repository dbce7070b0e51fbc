// The convergence basin of a matcher: from known rigid offsets of the true pose (angles
// about random axes x translations in random directions, fixed seed), how often does ICP return
// to it? A probe whose points correspond one to one to known "truth" points in the template frame
// (a gallery item's own registered scan) is moved by the offset M, aligned from the identity, and
// the result is judged by the RMS of |pose * probe_i - truth_i|, which is ~0 at the true pose
// M^-1. Success: that RMS within `success_mm` of the true pose's RMS.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "match/matcher.hpp"
#include "mpuface/scan.hpp"

namespace mpuface {

struct BasinSettings {
  std::vector<double> angles_deg = {0, 5, 10, 15};  // rotation magnitudes (degrees)
  std::vector<double> offsets_mm = {0, 5, 10, 15};  // translation magnitudes (mm)
  int trials = 10;              // per (angle, offset) cell; trial t uses case t % cases
  std::uint64_t seed = 6;       // axes and directions: the same seed gives the same offsets
  double success_mm = 0.1;      // success: final RMS <= the true pose's RMS + this (mm)
  double probe_spacing_mm = 2;  // harness: basin probes resampled like real probes (mm; 0 = all)
};

// One probe of the study: `truth` lies in gallery item `item`'s frame (the true pose is the
// identity); the study perturbs it. Normals are moved with the points.
struct BasinCase {
  std::size_t item = 0;
  Scan truth;
};

struct BasinCell {
  double angle_deg = 0, offset_mm = 0;
  int trials = 0, successes = 0;
  double median_rms_mm = 0, max_rms_mm = 0;  // of the final pose against the truth
  double mean_iterations = 0;
  double success_rate() const { return trials ? static_cast<double>(successes) / trials : 0.0; }
};

// One trial, kept so that failures can be looked at (which direction, how far it got).
struct BasinTrial {
  std::size_t cell = 0, item = 0;
  Eigen::Isometry3d offset = Eigen::Isometry3d::Identity();  // the perturbation applied
  double rms_mm = 0;                                         // final pose against the truth
  int iterations = 0;
  double inlier_fraction = 0;  // at the final pose (MatchResult)
  bool success = false;
};

struct BasinTable {
  std::vector<BasinCell> cells;  // angle-major: angles_deg[i] x offsets_mm[j] at i * |offsets| + j
  std::vector<BasinTrial> trials;                                   // every trial, cell-major
  const BasinCell* find(double angle_deg, double offset_mm) const;  // nullptr when absent
};

// A rigid motion turning by `angle_deg` about a uniformly random axis, then translating by
// `offset_mm` along a uniformly random direction; deterministic in (seed, stream).
Eigen::Isometry3d random_rigid_offset(double angle_deg, double offset_mm, std::uint64_t seed,
                                      std::uint64_t stream);

// RMS of |pose * probe_i - truth_i| over the points (mm); 0 for no points. Error(kUsage) when
// the sizes differ.
double pose_rms(const Eigen::Isometry3d& pose, const Scan& probe, const Scan& truth);

// Runs the study with `matcher` (already prepared with a gallery that holds every case's item):
// all perturbed probes go into one match_batch, from the identity. Error(kUsage) for no cases or
// an empty grid of offsets; errors of the matcher propagate.
BasinTable run_basin(const Matcher& matcher, const std::vector<BasinCase>& cases,
                     const BasinSettings& settings, const IcpSettings& icp);

}  // namespace mpuface
