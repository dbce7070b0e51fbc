// Finding the face in a capture that shows more than a face: hair, ears, neck, shoulders and
// the room behind, as depth cameras see a person. Landmark-free: nose-tip candidates by
// protrusion along the view direction, then a global registration of the mean face (the
// reference of frame_refine.hpp) to the scan around each candidate, multi-start over a grid of
// head rotations (Salah, Alyuz & Akarun 2008 register scans to an average face; the multi-start
// grid stands in for a global search). The best registration gives the face's frame, which the
// landmark detector may confirm, and the region of the scan that belongs to the face.
//
// Convention: the scan is in mm, +y is up and the sensor looks along -z (+z towards the
// viewer), as our scans and depth cameras' camera frames are (docs/formats.md).
#pragma once

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "face/scan_quality.hpp"
#include "mpuface/scan.hpp"
#include "registration/icp.hpp"

namespace mpuface {

struct NoseSearchSettings {
  float voxel_mm = 3.0f;  // the search runs on the scan resampled to this grid (>= its spacing)
  // Protrusion of a point: its z over the median z of the ring ring_inner-ring_outer mm around
  // it in x/y (the nose over cheeks, brow and lip), at the scales below.
  float ring_inner_mm = 25.0f, ring_outer_mm = 40.0f;
  float local_max_mm = 12.0f;      // a candidate is the highest point within this (x/y)
  float background_mm = 90.0f;     // ring points further behind are background, not face
  int min_sectors = 6;             // of 8 ring sectors that must hold face points
  float min_protrusion_mm = 4.0f;  // weaker peaks are no nose
  float suppression_mm = 25.0f;    // candidates at least this far apart
  int max_candidates = 4;          // the most protruding ones are kept (+ the nearest point)
  // Candidates further than this behind the capture's front (its nearest points) are the room,
  // not the subject: a nose lies within a head's depth (~200 mm) of the nearest point.
  float max_behind_front_mm = 150.0f;
  // A nose lies below the top of its head by at most max_below_top_mm: the highest surface
  // point within head_window_mm across and head_depth_mm in depth of a candidate. Measured on
  // the built-in head scenes, sfm3448 faces: true tips 180-245 mm (hair, heads pitched down by
  // 40 deg), the shoulders that pass the nose tests 295-345 mm. Candidates further below come
  // last (far_below_top), not never: a tall hat or a hand raised above the head is no shoulder.
  float max_below_top_mm = 265.0f;
  float head_window_mm = 80.0f, head_depth_mm = 120.0f;
  // The peaks are also sought along directions pitched by these angles (deg, < 0 looking down):
  // a whole head looking down by 35-40 deg shows its nose ridge nearer the sensor than its tip.
  // At most max_pitched_candidates of each join, those further than suppression_mm from the
  // others.
  std::array<float, 2> view_pitch_deg{-35.0f, 35.0f};  // 0 turns a direction off
  int max_pitched_candidates = 2;
};

struct NoseCandidatePoint {
  Eigen::Vector3f position = Eigen::Vector3f::Zero();
  float protrusion_mm = 0;
  float view_pitch_deg = 0;    // the direction it stands out along (0: the view direction)
  bool far_below_top = false;  // more than max_below_top_mm below the top of its surface
};

// The candidates, most protruding first; the point nearest the viewer (largest z) that is not a
// lone spike is always among them.
std::vector<NoseCandidatePoint> nose_tip_candidates(const Scan& scan, const ScanQuality& quality,
                                                    const NoseSearchSettings& s = {});

inline IcpSettings locate_face_icp_settings() {
  IcpSettings s;
  s.tolerance_start_mm = 20.0;
  s.tolerance_end_mm = 4.0;
  s.schedule_iterations = 10;
  s.max_iterations = 20;
  s.normal = CorrespondenceNormal::kProbeNormal;
  s.weighting = {false, false};  // a search in the scan's frame: no canonical heights
  return s;
}

struct LocateFaceSettings {
  bool enabled = true;
  NoseSearchSettings nose;
  // Start rotations of the mean face about each candidate (deg; yaw turns towards +x, pitch > 0
  // looks up). Frontal to ~40 deg off, which the registration's basin (~15-20 deg) covers.
  std::vector<float> start_yaw_deg{-30.0f, 0.0f, 30.0f};
  std::vector<float> start_pitch_deg{-45.0f, -20.0f, 0.0f, 20.0f, 45.0f};
  int max_candidates = 5;  // candidates along the view direction registered, most protruding first
  // (every pitched one is: nose.max_pitched_candidates bounds them); a pitched candidate is
  // registered only from the start pitches within this of its direction.
  float pitched_start_window_deg = 30.0f;
  float search_grid_mm = 3.0f;  // the scan resampled to this grid (at least its spacing)
  int search_points = 150;      // reference points in the search (every k-th)
  int search_iterations = 6;    // per start; then the best start of each of the best
  int finalists = 4;            // `finalists` candidates goes on ...
  int final_points = 600;       // ... with this many points
  IcpSettings icp = locate_face_icp_settings();  // the schedule of every start
  // Face-like: at least this share of the mean face's points on the scan (correct frames on
  // laser and depth-camera faces: 0.85-1.0; wrong ones on pitched faces 0.6-0.8; a plane or a
  // ball ~0.5-0.7) ...
  double min_inlier_fraction = 0.7;
  // ... and the located tip stands this far out of the ring 25-40 mm around it (less half a
  // depth step; located_protrusion in locate_face.cpp).
  double min_nose_protrusion_mm = 10.0;
  float max_tilt_deg = 70.0f;  // the face's up within this of the scan's +y (scans are upright)
  // Other places offered beside the chosen one (FaceLocation::alternatives): face-like finalists
  // whose located nose stands further out than the chosen one's, at least
  // alternative_min_distance_mm from it and from each other, the most protruding first. The
  // choice keeps the search's order (see locate_face.cpp: the most protruding finalist as the
  // winner fixed as many probes as it broke), and matching tries both.
  int max_alternatives = 1;
  float alternative_min_distance_mm = 25.0f;
  // The region kept around the found face, a box in its canonical frame (mm): generous, so
  // that a face-only scan loses nothing; hair above, neck and shoulders below, the back of the
  // head and the room behind are dropped.
  float region_half_width_mm = 100.0f;
  float region_above_mm = 125.0f, region_below_mm = 110.0f, region_behind_mm = 120.0f;
  // ... and, whatever the frame, every point within this of the located nose tip: a frame found
  // turned (a pitched face registered with its nose on the brow) must not cut the face away.
  float region_radius_mm = 130.0f;
  // The region replaces the scan only where it drops at least this share of it: a capture that
  // holds clearly more than a face. A face-only scan stays whole, so that its MPU octree, and
  // the landmarks found on its coarse levels, are those of the face alone.
  float region_min_cut = 0.15f;
};

struct FaceLocation {
  bool found = false;
  Eigen::Isometry3d to_canonical = Eigen::Isometry3d::Identity();  // scan -> mean-face frame
  double inlier_fraction = 0;  // of the mean face's points within the final tolerance
  double rms_mm = 0;           // of those
  double confidence = 0;       // 0..1 from the inlier share
  int candidates = 0;          // nose candidates registered
  std::string reason;          // why not found, else what was found
  // Scan -> mean-face frames of other places the mean face fits as a face and whose nose stands
  // out more (LocateFaceSettings::max_alternatives): where the search may have chosen wrong.
  std::vector<Eigen::Isometry3d> alternatives;
};

FaceLocation locate_face(const Scan& scan, const ScanQuality& quality,
                         const LocateFaceSettings& s = {});

// How well the mean face fits `scan` from the frame `to_canonical` (scan -> canonical) after a
// short ICP: the same reference points every time, so the fits of different frames compare.
struct MeanFaceFit {
  double inlier_fraction = 0;
  double rms_mm = 0;
};
MeanFaceFit fit_mean_face(const Scan& scan, const ScanQuality& quality,
                          const Eigen::Isometry3d& to_canonical, const LocateFaceSettings& s = {});

// The points of `scan` inside the region box of `location` (same frame as `scan`).
Scan cut_face_region(const Scan& scan, const FaceLocation& location, const LocateFaceSettings& s);

}  // namespace mpuface
