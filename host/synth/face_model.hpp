// Linear morphable face models: v = mean + sum_k a_k identity[k] + sum_e w_e expression[e].
// Two sources: the fmm-1 layout on disk (docs/design/fmm-1.md) and a built-in procedural
// face that needs no data files.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mpuface/scan.hpp"

namespace mpuface::synth {

// Landmark names shared by fmm-1 and the built-in model ("right"/"left": the subject's own).
inline constexpr const char* kLandmarkNames[] = {"nose_tip",
                                                 "nose_bridge",
                                                 "right_eye_inner",
                                                 "left_eye_inner",
                                                 "right_eye_outer",
                                                 "left_eye_outer",
                                                 "mouth_right",
                                                 "mouth_left",
                                                 "upper_lip",
                                                 "lower_lip",
                                                 "chin"};

struct FaceModel {
  std::string name;
  std::size_t vertex_count = 0;
  std::vector<float> mean;                    // V x 3, mm; axes: +x subject left, +y up, +z out
  std::vector<Triangle> triangles;            // counter-clockwise seen from outside
  std::vector<std::string> identity_names;    // K
  std::vector<float> identity;                // K x V x 3, mode k at +1 sd, displacement
  std::vector<std::string> expression_names;  // E
  std::vector<float> expressions;             // E x V x 3, full activation, displacement
  std::map<std::string, std::uint32_t> landmarks;  // name -> vertex index

  std::size_t identity_modes() const { return identity_names.size(); }
  std::size_t expression_count() const { return expression_names.size(); }
  // Index of the expression called `name`, or -1.
  int expression_index(const std::string& name) const;
};

// Reads model.json, mean.f32, triangles.u32, identity.f32, expression.f32 from `dir`, trusting
// only model.json for counts. Wrong file sizes, indices out of range, unknown landmarks or
// non-finite values give Error(kParse) naming the file and the problem.
FaceModel load_fmm(const std::filesystem::path& dir);

// The procedural face (forehead, brow ridge, eye sockets with eyeballs, nose bridge/tip/alae,
// cheeks, lips, chin, jaw). Identity modes vary nose length/width/height, eye spacing, face
// width/length and chin; expressions include "smile", "open_mouth" and asymmetric gestures.
// Less realistic than sfm3448: smooth analytic shapes, no skin detail.
FaceModel builtin_face_model();

// "builtin" or an fmm-1 directory.
FaceModel load_face_model(const std::string& spec);

// Loop subdivision (OpenMesh) applied to the mean and to every mode: subdivision is linear in
// the vertex positions, so subdividing once here equals subdividing every instance. Original
// vertices keep their indices, so landmarks stay valid. Stops early once the mean mesh's longest
// edge is <= max_edge_mm.
FaceModel subdivide(const FaceModel& model, int max_levels = 2, float max_edge_mm = 1.5f);

struct FaceMesh {
  std::vector<Eigen::Vector3f> vertices;
  std::vector<Triangle> triangles;
  std::map<std::string, Eigen::Vector3f> landmarks;  // positions of the landmark vertices
};

// Coefficients shorter than the model's mode counts are zero-padded; longer ones are an error.
FaceMesh instantiate(const FaceModel& model, std::span<const float> identity,
                     std::span<const float> expression);

}  // namespace mpuface::synth
