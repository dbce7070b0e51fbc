// The canonical face frame: origin at the nose tip, x from the subject's right inner
// eye corner to the left one, y up within the face plane, z out of the face. Built from the
// three landmarks, and the rigid least-squares fit (Kabsch / Horn) that registers point sets.
#pragma once

#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace mpuface {

struct FaceTriangle {
  Eigen::Vector3d nose_tip = Eigen::Vector3d::Zero();
  Eigen::Vector3d right_eye_inner = Eigen::Vector3d::Zero();  // subject's right
  Eigen::Vector3d left_eye_inner = Eigen::Vector3d::Zero();
};

struct FrameSettings {
  // The landmark triangle leans back: the eye corners sit ~30 mm above and ~30 mm behind the
  // nose tip. y0 = (eye midpoint - nose tip) orthogonalised against x leans back by about this
  // angle from the face's vertical; the frame turns it forward by this much about x, so that y
  // is "up within the face plane" and z points out of the face.
  double tilt_deg = 45.0;
  double min_eye_distance_mm = 5.0;  // closer corners: Error(kUsage) (degenerate triangle)
};

// The rigid transform scan -> canonical frame (rotation and translation only).
// Throws Error(kUsage) for a degenerate triangle (coincident or collinear points).
Eigen::Isometry3d canonical_transform(const FaceTriangle& t, const FrameSettings& s = {});

// Least-squares rigid transform T minimising sum w_i |T src_i - dst_i|^2 (Kabsch, with the
// reflection fix). Needs at least 3 non-collinear points of positive weight, else Error(kUsage).
// Empty weights: all 1.
Eigen::Isometry3d kabsch(const std::vector<Eigen::Vector3d>& src,
                         const std::vector<Eigen::Vector3d>& dst,
                         const std::vector<double>& weights = {});

// Angle of a rotation (degrees), e.g. of A * B^-1 to compare two frames.
double rotation_angle_deg(const Eigen::Matrix3d& r);

}  // namespace mpuface
