// The expression-stable upper face (Hu & Liu: "only the upper part of the face"): eyes, nose and
// the brows above them, without the mouth and chin. A box in the canonical frame (frame.hpp)
// with rounded lower corners, every bound a parameter in mm.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "mpuface/scan.hpp"

namespace mpuface {

struct CropSettings {
  float below_mm = 18.0f;          // keep y >= -below_mm (the nose base, above the upper lip)
  float above_mm = 60.0f;          // keep y <= above_mm (brows and lower forehead)
  float half_width_mm = 55.0f;     // keep |x| <= half_width_mm (to the outer eye corners and past)
  float depth_mm = 70.0f;          // keep z >= -depth_mm (drops ears, neck and hair behind)
  float corner_radius_mm = 25.0f;  // the two lower corners are rounded (cheeks below the eyes)
};

// True where a canonical-frame point lies inside the crop.
bool in_upper_face(const Eigen::Vector3f& canonical_point, const CropSettings& s = {});

// The scan moved into the canonical frame by `to_canonical` (points and normals), keeping the
// points inside the crop; triangles are kept where all three corners are kept.
Scan crop_upper_face(const Scan& scan, const Eigen::Isometry3d& to_canonical,
                     const CropSettings& s = {});

// Moves a scan rigidly (points, normals; triangles unchanged).
Scan transform_scan(const Scan& scan, const Eigen::Isometry3d& t);

}  // namespace mpuface
