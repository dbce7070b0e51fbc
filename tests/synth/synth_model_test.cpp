// Morphable face models: the fmm-1 reader (sfm3448 and malformed copies) and instancing. The
// built-in face is covered by synth_builtin_face_test.cpp, subdivision by synth_subdivide_test.cpp.
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>

#include <nlohmann/json.hpp>

#include "synth/face_model.hpp"
#include "synth_test_meshes.hpp"
#include "test_util.hpp"

namespace mpuface::synth {
namespace {

using mpuface::testing::expect_error;
using mpuface::testing::temp_dir;
using mpuface::testing::write_file;
using nlohmann::json;
namespace fs = std::filesystem;

template <typename T>
std::string bytes_of(const std::vector<T>& values) {
  std::string bytes(values.size() * sizeof(T), '\0');
  if (!values.empty()) std::memcpy(bytes.data(), values.data(), bytes.size());
  return bytes;
}

json model_json(const FaceModel& m) {
  return {{"format", "fmm-1"},
          {"name", m.name},
          {"units", "mm"},
          {"vertices", m.vertex_count},
          {"triangles", m.triangles.size()},
          {"identity_modes", m.identity_modes()},
          {"identity_names", m.identity_names},
          {"expressions", m.expression_names},
          {"landmarks", m.landmarks}};
}

// Writes `m` in the fmm-1 layout, with `doc` as model.json.
void write_fmm(const fs::path& dir, const FaceModel& m, const json& doc) {
  write_file(dir / "model.json", doc.dump(1));
  write_file(dir / "mean.f32", bytes_of(m.mean));
  write_file(dir / "identity.f32", bytes_of(m.identity));
  write_file(dir / "expression.f32", bytes_of(m.expressions));
  std::vector<std::uint32_t> indices;
  for (const Triangle& t : m.triangles) indices.insert(indices.end(), t.begin(), t.end());
  write_file(dir / "triangles.u32", bytes_of(indices));
}

using testing::highest_vertex;
using testing::vertex;

TEST(FmmReader, LoadsSfm3448) {
  const fs::path sfm = mpuface::testing::sfm3448_dir();
  if (!fs::exists(sfm)) GTEST_SKIP() << "sfm3448 not found at " << sfm << "; skipping";
  const auto t0 = std::chrono::steady_clock::now();
  const FaceModel m = load_fmm(sfm);
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  std::printf("load_fmm(sfm3448): %.1f ms\n", ms);
  EXPECT_EQ(m.name, "sfm3448");
  EXPECT_EQ(m.vertex_count, 3448u);
  EXPECT_EQ(m.triangles.size(), 6736u);
  EXPECT_EQ(m.identity_modes(), 63u);
  EXPECT_EQ(m.expression_count(), 6u);
  EXPECT_EQ(m.identity.size(), 63u * 3448 * 3);
  EXPECT_EQ(m.expression_index("happiness"), 3);
  EXPECT_EQ(m.expression_index("smile"), -1);
  for (const char* name : kLandmarkNames) EXPECT_TRUE(m.landmarks.contains(name)) << name;
  const float tip_z = vertex(m, m.landmarks.at("nose_tip")).z();
  EXPECT_NEAR(tip_z, vertex(m, highest_vertex(m)).z(), 0.1f);
  EXPECT_LT(vertex(m, m.landmarks.at("right_eye_inner")).x(), 0.0f);  // subject's right = -x
}

TEST(FmmReader, Sfm3448TruncatedIdentityNamesSizes) {
  const fs::path sfm = mpuface::testing::sfm3448_dir();
  if (!fs::exists(sfm)) GTEST_SKIP() << "sfm3448 not found at " << sfm << "; skipping";
  const fs::path dir = temp_dir("");
  for (const char* f : {"model.json", "mean.f32", "triangles.u32", "expression.f32"})
    fs::copy_file(sfm / f, dir / f);
  std::ifstream in(sfm / "identity.f32", std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  write_file(dir / "identity.f32", bytes.substr(0, bytes.size() - 8));
  expect_error([&] { load_fmm(dir); }, ErrorKind::kParse,
               "identity.f32: 2606680 bytes, expected 2606688 for 63 x 3448 x 3 float32");
}

// A valid small model (the built-in face) written to disk, then broken in one way per case.
class FmmMalformed : public ::testing::Test {
 protected:
  void SetUp() override {
    model_ = builtin_face_model();
    dir_ = temp_dir("");
    doc_ = model_json(model_);
  }
  void expect(const std::string& fragment, ErrorKind kind = ErrorKind::kParse) {
    write_fmm(dir_, model_, doc_);
    expect_error([&] { load_fmm(dir_); }, kind, fragment);
  }
  FaceModel model_;
  fs::path dir_;
  json doc_;
};

TEST_F(FmmMalformed, ValidCopyLoads) {
  write_fmm(dir_, model_, doc_);
  const FaceModel m = load_fmm(dir_);
  EXPECT_EQ(m.mean, model_.mean);
  EXPECT_EQ(m.identity, model_.identity);
  EXPECT_EQ(m.expressions, model_.expressions);
  EXPECT_EQ(m.triangles, model_.triangles);
  EXPECT_EQ(m.landmarks, model_.landmarks);
  EXPECT_EQ(m.expression_names, model_.expression_names);
}

TEST_F(FmmMalformed, WrongFormat) {
  doc_["format"] = "fmm-2";
  expect("model.json: format is 'fmm-2', expected 'fmm-1'");
}
TEST_F(FmmMalformed, MissingKey) {
  doc_.erase("vertices");
  expect("model.json: missing key 'vertices'");
}
TEST_F(FmmMalformed, WrongType) {
  doc_["triangles"] = "many";
  expect("key 'triangles' must be a non-negative integer");
  doc_["triangles"] = -4;
  expect("key 'triangles' must be a non-negative integer");
  doc_["triangles"] = model_.triangles.size();
  doc_["landmarks"] = json::array();
  expect("key 'landmarks' must be an object");
}
TEST_F(FmmMalformed, ZeroOrAbsurdCounts) {
  doc_["vertices"] = 0;
  expect("key 'vertices' is 0, expected 1 to 10000000");
  doc_["vertices"] = 20'000'000'000LL;
  expect("key 'vertices' is 20000000000");
}
TEST_F(FmmMalformed, CountsDisagreeWithFiles) {
  doc_["vertices"] = model_.vertex_count + 1;
  expect("mean.f32: " + std::to_string(model_.mean.size() * 4) + " bytes, expected " +
         std::to_string(model_.mean.size() * 4 + 12) + " for " +
         std::to_string(model_.vertex_count + 1) + " x 3 float32");
  doc_ = model_json(model_);
  doc_["identity_modes"] = 3;
  expect("key 'identity_names' has 11 names, expected 3");
  model_.triangles.pop_back();
  doc_ = model_json(model_);
  doc_["triangles"] = model_.triangles.size() + 1;
  expect("triangles.u32: ");
}
TEST_F(FmmMalformed, TriangleIndexOutOfRange) {
  model_.triangles[5][1] = static_cast<std::uint32_t>(model_.vertex_count);
  expect("triangles.u32: triangle 5 has vertex index " + std::to_string(model_.vertex_count) +
         ", out of range");
}
TEST_F(FmmMalformed, LandmarkProblems) {
  doc_["landmarks"]["chin"] = model_.vertex_count;
  expect("landmark 'chin' is vertex " + std::to_string(model_.vertex_count) + ", out of range");
  doc_["landmarks"].erase("chin");
  expect("model.json: missing landmark 'chin'");
}
TEST_F(FmmMalformed, NonFiniteValues) {
  model_.mean[3 * 7 + 1] = std::numeric_limits<float>::quiet_NaN();
  expect("mean.f32: value is not finite (vertex 7 y)");
  model_.mean[3 * 7 + 1] = 0.0f;
  model_.expressions[model_.mean.size() + 5] = std::numeric_limits<float>::infinity();
  expect("expression.f32: value is not finite (mode 1, vertex 1 z)");
}
TEST_F(FmmMalformed, BadJsonAndMissingFiles) {
  write_fmm(dir_, model_, doc_);
  write_file(dir_ / "model.json", "{\"format\": \"fmm-1\",");
  expect_error([&] { load_fmm(dir_); }, ErrorKind::kParse, "model.json: invalid JSON");
  write_fmm(dir_, model_, doc_);
  fs::remove(dir_ / "expression.f32");
  expect_error([&] { load_fmm(dir_); }, ErrorKind::kIo, "expression.f32: cannot open");
  expect_error([&] { load_fmm(dir_ / "nowhere"); }, ErrorKind::kIo, "model.json: cannot open");
  // A missing model folder names itself and the built-in alternative.
  expect_error([&] { load_fmm(dir_ / "nowhere"); }, ErrorKind::kIo,
               "(no folder " + (dir_ / "nowhere").string() +
                   "); --model builtin uses the built-in procedural face");
  expect_error([&] { load_face_model((dir_ / "nowhere").string()); }, ErrorKind::kIo, "model.json");
}

TEST(FaceModel, InstantiateIsLinear) {
  const FaceModel m = builtin_face_model();
  std::vector<float> id(m.identity_modes()), ex(m.expression_count());
  for (std::size_t k = 0; k < id.size(); ++k) id[k] = 0.3f * static_cast<float>(k) - 1.0f;
  for (std::size_t e = 0; e < ex.size(); ++e) ex[e] = 0.1f * static_cast<float>(e);
  const FaceMesh mesh = instantiate(m, id, ex);
  ASSERT_EQ(mesh.vertices.size(), m.vertex_count);
  EXPECT_EQ(mesh.triangles, m.triangles);
  const std::size_t n = m.vertex_count * 3;
  for (std::size_t i = 0; i < n; i += 37) {
    double v = m.mean[i];
    for (std::size_t k = 0; k < id.size(); ++k) v += id[k] * m.identity[k * n + i];
    for (std::size_t e = 0; e < ex.size(); ++e) v += ex[e] * m.expressions[e * n + i];
    EXPECT_NEAR(mesh.vertices[i / 3][static_cast<int>(i % 3)], v, 1e-4);
  }
  for (const auto& [name, index] : m.landmarks)
    EXPECT_EQ(mesh.landmarks.at(name), mesh.vertices[index]);
  // Short coefficient arrays are zero-padded; long ones or non-finite values are usage errors.
  EXPECT_EQ(instantiate(m, std::vector<float>{0.0f}, {}).vertices, instantiate(m, {}, {}).vertices);
  std::vector<float> too_long(m.identity_modes() + 1, 0.0f);
  expect_error([&] { instantiate(m, too_long, {}); }, ErrorKind::kUsage, "identity coefficients");
  std::vector<float> bad_ex{std::numeric_limits<float>::quiet_NaN()};
  expect_error([&] { instantiate(m, {}, bad_ex); }, ErrorKind::kUsage, "not finite");
}

}  // namespace
}  // namespace mpuface::synth
