// How a scan file is read: the camera of a depth image, the unit of the file's lengths and the
// axis that points up in it. Every reader's points (and normals) are mapped into mpuface's frame
// after parsing: millimetres, +y up, the face looking along +z (its nose the largest z).
// docs/formats.md describes the options and the camera-frame convention.
#pragma once

#include <optional>

namespace mpuface {

// A pinhole camera (OpenCV's and Kinect's intrinsic parameters), for depth images. The point of
// pixel (u, v) with depth d = value * scale is
//   x = (u - cx) d / fx,   y = -(v - cy) d / fy,   z = -d
// in the camera frame (+x right, +y up, +z towards the camera, so nearer is larger z).
struct CameraIntrinsics {
  double fx = 0;       // focal length along the columns (pixels), > 0
  double fy = 0;       // focal length along the rows (pixels), > 0
  double cx = 0;       // principal point: column (pixels), >= 0
  double cy = 0;       // principal point: row (pixels), >= 0
  double scale = 1.0;  // length per depth unit, in ScanReadOptions::units (mm by default); > 0
};

// The unit of the lengths in the file; coordinates are multiplied into millimetres.
enum class LengthUnit { kMillimetre, kCentimetre, kMetre };

// The file's up axis. kZ: a Z-up file whose face looks along -y (Blender, 3ds Max), mapped by
// (x, y, z) -> (x, z, -y). kNegY: Y-down, face along -z (a camera's optical frame: OpenCV, PCL),
// (x, y, z) -> (x, -y, -z). kNegZ: Z-down, face along +y, (x, y, z) -> (x, -z, y).
enum class UpAxis { kY, kZ, kNegY, kNegZ };

struct ScanReadOptions {
  std::optional<CameraIntrinsics> intrinsics;  // needed by depth images (PNG), ignored otherwise
  LengthUnit units = LengthUnit::kMillimetre;
  UpAxis up_axis = UpAxis::kY;
};

}  // namespace mpuface
