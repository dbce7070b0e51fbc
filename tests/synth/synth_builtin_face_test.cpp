// The built-in procedural face: layout like sfm3448, a fold-free height field at extreme
// coefficients, identity modes and expressions acting as their names say.
#include <cmath>

#include <Eigen/Geometry>

#include "synth/face_model.hpp"
#include "synth_test_meshes.hpp"
#include "test_util.hpp"

namespace mpuface::synth {
namespace {

using testing::highest_vertex;
using testing::vertex;

Eigen::Vector3f landmark(const FaceMesh& mesh, const char* name) {
  return mesh.landmarks.at(name);
}

TEST(BuiltinFace, LayoutLikeSfm3448) {
  const FaceModel m = load_face_model("builtin");
  EXPECT_EQ(m.name, "builtin");
  EXPECT_EQ(m.mean.size(), m.vertex_count * 3);
  EXPECT_GE(m.identity_modes(), 8u);
  for (const char* name : kLandmarkNames) ASSERT_TRUE(m.landmarks.contains(name)) << name;
  EXPECT_EQ(m.landmarks.at("nose_tip"), highest_vertex(m));
  const Eigen::Vector3f tip = vertex(m, m.landmarks.at("nose_tip"));
  EXPECT_NEAR(tip.x(), 0.0f, 0.5f);
  EXPECT_NEAR(tip.y(), -2.0f, 4.0f);
  EXPECT_NEAR(tip.z(), 3.0f, 5.0f);
  const Eigen::Vector3f r = vertex(m, m.landmarks.at("right_eye_inner"));
  const Eigen::Vector3f l = vertex(m, m.landmarks.at("left_eye_inner"));
  EXPECT_LT(r.x(), 0.0f);
  EXPECT_GT((l - r).norm(), 25.0f);
  EXPECT_LT((l - r).norm(), 45.0f);
  EXPECT_GT(vertex(m, m.landmarks.at("nose_bridge")).y(), tip.y() + 30.0f);
  EXPECT_LT(vertex(m, m.landmarks.at("chin")).y(), vertex(m, m.landmarks.at("lower_lip")).y());
  for (const char* e : {"smile", "open_mouth", "laugh", "smirk_left", "brow_raise_right",
                        "cheek_puff_left", "frown"})
    EXPECT_GE(m.expression_index(e), 0) << e;
  // Deterministic.
  const FaceModel again = builtin_face_model();
  EXPECT_EQ(again.mean, m.mean);
  EXPECT_EQ(again.identity, m.identity);
}

// Every triangle keeps a positive area seen from +z (a height field without folds), also at
// +-3 sd of each identity mode and at each full expression.
TEST(BuiltinFace, NoFoldsAtExtremes) {
  const FaceModel m = builtin_face_model();
  const auto check = [&](const FaceMesh& mesh, const std::string& what) {
    int folded = 0;
    for (const Triangle& t : mesh.triangles) {
      const Eigen::Vector3f a = mesh.vertices[t[0]], b = mesh.vertices[t[1]],
                            c = mesh.vertices[t[2]];
      if ((b - a).cross(c - a).z() <= 0.0f) ++folded;
    }
    EXPECT_EQ(folded, 0) << what;
  };
  check(instantiate(m, {}, {}), "mean");
  for (std::size_t k = 0; k < m.identity_modes(); ++k) {
    for (float a : {-3.0f, 3.0f}) {
      std::vector<float> id(m.identity_modes(), 0.0f);
      id[k] = a;
      check(instantiate(m, id, {}), m.identity_names[k]);
    }
  }
  for (std::size_t e = 0; e < m.expression_count(); ++e) {
    std::vector<float> ex(m.expression_count(), 0.0f);
    ex[e] = 1.0f;
    check(instantiate(m, {}, ex), m.expression_names[e]);
  }
}

FaceMesh with_identity(const FaceModel& m, const std::string& name, float a) {
  std::vector<float> id(m.identity_modes(), 0.0f);
  for (std::size_t k = 0; k < id.size(); ++k)
    if (m.identity_names[k] == name) id[k] = a;
  return instantiate(m, id, {});
}

TEST(BuiltinFace, IdentityModesActAsNamed) {
  const FaceModel m = builtin_face_model();
  const FaceMesh base = instantiate(m, {}, {});
  const auto dist = [](const FaceMesh& f, const char* a, const char* b) {
    return (landmark(f, a) - landmark(f, b)).norm();
  };
  const FaceMesh nose_length = with_identity(m, "nose_length", 1.0f);
  EXPECT_GT(dist(nose_length, "nose_bridge", "nose_tip"),
            dist(base, "nose_bridge", "nose_tip") + 1.5f);
  EXPECT_GT(landmark(with_identity(m, "nose_height", 1.0f), "nose_tip").z(),
            landmark(base, "nose_tip").z() + 1.5f);
  const FaceMesh eyes = with_identity(m, "eye_spacing", 1.0f);
  EXPECT_GT(dist(eyes, "left_eye_inner", "right_eye_inner"),
            dist(base, "left_eye_inner", "right_eye_inner") + 2.0f);
  EXPECT_NEAR(landmark(eyes, "nose_tip").x(), 0.0f, 1e-3f);
  const FaceMesh wide = with_identity(m, "face_width", 1.0f);
  EXPECT_GT(dist(wide, "left_eye_outer", "right_eye_outer"),
            dist(base, "left_eye_outer", "right_eye_outer") + 2.0f);
  const FaceMesh longer = with_identity(m, "face_length", 1.0f);
  EXPECT_GT(dist(longer, "nose_bridge", "chin"), dist(base, "nose_bridge", "chin") + 3.0f);
  EXPECT_GT(landmark(with_identity(m, "chin", 1.0f), "chin").z(),
            landmark(base, "chin").z() + 1.0f);
  // The widest point of the nose (vertices beside the tip, at the alae) moves outwards.
  float ala_base = 0.0f, ala_wide = 0.0f;
  const FaceMesh nose_width = with_identity(m, "nose_width", 1.0f);
  for (std::size_t i = 0; i < base.vertices.size(); ++i) {
    if (std::abs(base.vertices[i].y() + 7.0f) < 1.6f &&
        std::abs(base.vertices[i].x() - 12.0f) < 1.6f) {
      ala_base = base.vertices[i].x();
      ala_wide = nose_width.vertices[i].x();
    }
  }
  EXPECT_GT(ala_wide, ala_base + 0.8f);
  // Every mode moves something by a plausible amount at +1 sd.
  for (std::size_t k = 0; k < m.identity_modes(); ++k) {
    float largest = 0.0f;
    for (std::size_t i = 0; i < m.vertex_count * 3; ++i)
      largest = std::max(largest, std::abs(m.identity[k * m.vertex_count * 3 + i]));
    EXPECT_GT(largest, 0.8f) << m.identity_names[k];
    EXPECT_LT(largest, 12.0f) << m.identity_names[k];
  }
}

FaceMesh with_expression(const FaceModel& m, const char* name, float w = 1.0f) {
  std::vector<float> ex(m.expression_count(), 0.0f);
  ex.at(static_cast<std::size_t>(m.expression_index(name))) = w;
  return instantiate(m, {}, ex);
}

TEST(BuiltinFace, ExpressionsMoveTheFace) {
  const FaceModel m = builtin_face_model();
  const FaceMesh base = instantiate(m, {}, {});
  const auto moved = [&](const FaceMesh& f, const char* name) {
    return Eigen::Vector3f(landmark(f, name) - landmark(base, name));
  };
  const FaceMesh smile = with_expression(m, "smile");
  EXPECT_GT(moved(smile, "mouth_left").y(), 2.0f);
  EXPECT_GT(moved(smile, "mouth_right").y(), 2.0f);
  EXPECT_GT(moved(smile, "mouth_left").x(), 2.0f);
  EXPECT_LT(moved(smile, "mouth_right").x(), -2.0f);
  const FaceMesh open = with_expression(m, "open_mouth");
  EXPECT_LT(moved(open, "lower_lip").y(), -8.0f);
  EXPECT_LT(moved(open, "chin").y(), -8.0f);
  EXPECT_LT(std::abs(moved(open, "upper_lip").y()), 1.0f);
  // The parted lips leave a deep recess between them.
  float deepest = 0.0f;
  for (std::size_t i = 0; i < base.vertices.size(); ++i)
    if (std::abs(base.vertices[i].x()) < 10.0f)
      deepest = std::min(deepest, open.vertices[i].z() - base.vertices[i].z());
  EXPECT_LT(deepest, -15.0f);
  const FaceMesh smirk = with_expression(m, "smirk_left");
  EXPECT_GT(moved(smirk, "mouth_left").y(), 2.0f);
  EXPECT_LT(std::abs(moved(smirk, "mouth_right").y()), 0.5f);
  const FaceMesh frown = with_expression(m, "frown");
  EXPECT_LT(moved(frown, "mouth_left").y(), -1.5f);
  EXPECT_GT(moved(with_expression(m, "laugh"), "mouth_left").y(), 2.0f);
  // Asymmetric gestures: compare mirrored vertices of the brow and the cheek.
  const FaceMesh brow = with_expression(m, "brow_raise_right");
  const FaceMesh puff = with_expression(m, "cheek_puff_left");
  for (std::size_t i = 0; i < base.vertices.size(); ++i) {
    const Eigen::Vector3f p = base.vertices[i];
    if (std::abs(p.y() - 48.0f) < 1.6f && std::abs(std::abs(p.x()) - 30.0f) < 1.6f) {
      EXPECT_EQ(brow.vertices[i].y() - p.y() > 3.0f, p.x() < 0.0f) << p.transpose();
    }
    if (std::abs(p.y() + 28.0f) < 1.6f && std::abs(std::abs(p.x()) - 33.0f) < 1.6f) {
      EXPECT_EQ(puff.vertices[i].z() - p.z() > 4.0f, p.x() > 0.0f) << p.transpose();
    }
  }
}

// Left/right pairs mirror each other, and symmetric modes keep the midline on x = 0.
TEST(BuiltinFace, MirrorSymmetric) {
  const FaceModel m = builtin_face_model();
  for (const char* side : {"eye_inner", "eye_outer"}) {
    const Eigen::Vector3f r = vertex(m, m.landmarks.at(std::string("right_") + side));
    const Eigen::Vector3f l = vertex(m, m.landmarks.at(std::string("left_") + side));
    EXPECT_LT((Eigen::Vector3f(-r.x(), r.y(), r.z()) - l).norm(), 1e-4f) << side;
  }
  const std::size_t n = m.vertex_count * 3;
  const auto midline_x = [&](const std::vector<float>& modes, std::size_t k) {
    float worst = 0.0f;
    for (std::size_t i = 0; i < m.vertex_count; ++i)
      if (m.mean[3 * i] == 0.0f) worst = std::max(worst, std::abs(modes[k * n + 3 * i]));
    return worst;
  };
  for (std::size_t k = 0; k < m.identity_modes(); ++k)
    EXPECT_LT(midline_x(m.identity, k), 1e-5f) << m.identity_names[k];
  for (const char* e : {"smile", "open_mouth", "laugh", "frown"})
    EXPECT_LT(midline_x(m.expressions, static_cast<std::size_t>(m.expression_index(e))), 1e-5f)
        << e;
}

}  // namespace
}  // namespace mpuface::synth
