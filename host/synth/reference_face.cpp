// The reference face of the frame refinement (face/reference_face.hpp), built from the built-in
// model. Run only by the tool that writes the asset and by the test that checks it.
#include "synth/reference_face.hpp"

#include "face/crop.hpp"
#include "face/face_settings.hpp"
#include "face/frame.hpp"
#include "face/landmarks.hpp"
#include "geometry/preprocess.hpp"
#include "synth/dataset.hpp"
#include "synth/face_model.hpp"
#include "synth/scanner.hpp"

namespace mpuface::synth {

namespace {

// The reference is cropped wider than the scans (whose crop is the templates', crop.hpp): a scan
// cropped in a frame that is still off reaches a little past the standard box, and its border
// points should find their true counterparts rather than pile onto the reference's border.
CropSettings reference_crop() {
  CropSettings c;
  c.below_mm = 30.0f;
  c.above_mm = 75.0f;
  c.half_width_mm = 70.0f;
  c.depth_mm = 85.0f;
  return c;
}
// The reference's spacing (mm): finer than the scans' 2 mm, so that the nearest reference point
// is close to the true closest point (point-to-plane absorbs the rest).
constexpr float kReferenceSpacingMm = 1.0f;

}  // namespace

// The built-in model's mean neutral face, frontal, through the "clean" scanner (no artefacts),
// put in its canonical frame by the HK pipeline that gives the probes and templates theirs. If
// HK failed on it, the true landmark triangle gives the frame instead (the same frame function).
Scan build_reference_upper_face() {
  const FaceModel model = subdivide(builtin_face_model());
  const FaceMesh face = instantiate(model, {}, {});
  const Preset preset = make_preset("clean");
  const SceneMesh scene{face.vertices, face.triangles, {}};
  const Scan scan = range_image_to_scan(cast_range_image(scene, preset.camera), preset.max_edge_mm);
  const LandmarkResult lm = locate_landmarks(scan, face_mpu_settings());
  Eigen::Isometry3d to_canonical = lm.to_canonical;
  if (lm.method != LandmarkMethod::kHk) {
    const auto at = [&](const char* name) { return face.landmarks.at(name).cast<double>(); };
    to_canonical =
        canonical_transform({at("nose_tip"), at("right_eye_inner"), at("left_eye_inner")});
  }
  return resample_uniform(crop_upper_face(scan, to_canonical, reference_crop()),
                          kReferenceSpacingMm);
}

}  // namespace mpuface::synth
