// Loop subdivision of morphable models: OpenMesh's LoopT as the reference, counts, indices,
// linearity (subdividing an instance = instancing the subdivided model), flatness, early stop.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <set>

#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Tools/Subdivider/Uniform/LoopT.hh>

#include "synth/face_model.hpp"
#include "test_util.hpp"

namespace mpuface::synth {
namespace {

using mpuface::testing::expect_error;
namespace fs = std::filesystem;

struct DoubleTraits : OpenMesh::DefaultTraits {
  typedef OpenMesh::Vec3d Point;
};
using RefMesh = OpenMesh::TriMesh_ArrayKernelT<DoubleTraits>;

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// Best of several runs of instantiate() with every coefficient non-zero (the machine is shared).
double instantiate_ms(const FaceModel& m) {
  const std::vector<float> id(m.identity_modes(), 0.5f), ex(m.expression_count(), 0.2f);
  double best = 1e9;
  for (int r = 0; r < 10; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    const FaceMesh mesh = instantiate(m, id, ex);
    best = std::min(best, ms_since(t0));
    EXPECT_EQ(mesh.vertices.size(), m.vertex_count);
  }
  return best;
}

// A model holding only the positions of `mesh`.
FaceModel shape_only(const FaceModel& like, const FaceMesh& mesh) {
  FaceModel m;
  m.name = like.name;
  m.vertex_count = mesh.vertices.size();
  for (const Eigen::Vector3f& v : mesh.vertices)
    m.mean.insert(m.mean.end(), v.data(), v.data() + 3);
  m.triangles = mesh.triangles;
  m.landmarks = like.landmarks;
  return m;
}

// A flat rectangular grid (with boundary) on the plane z = a x + b y + c.
FaceModel plane(int nx, int ny, float a, float b, float c) {
  FaceModel m;
  m.name = "plane";
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const float x = 4.0f * static_cast<float>(i), y = 4.0f * static_cast<float>(j);
      m.mean.insert(m.mean.end(), {x, y, a * x + b * y + c});
    }
  m.vertex_count = static_cast<std::size_t>(nx * ny);
  for (int j = 0; j + 1 < ny; ++j)
    for (int i = 0; i + 1 < nx; ++i) {
      const auto v = [&](int di, int dj) {
        return static_cast<std::uint32_t>((j + dj) * nx + i + di);
      };
      m.triangles.push_back({v(0, 0), v(1, 0), v(1, 1)});
      m.triangles.push_back({v(0, 0), v(1, 1), v(0, 1)});
    }
  return m;
}

std::size_t edge_count(const std::vector<Triangle>& triangles) {
  std::set<std::pair<std::uint32_t, std::uint32_t>> edges;
  for (const Triangle& t : triangles)
    for (int c = 0; c < 3; ++c) edges.insert(std::minmax(t[c], t[(c + 1) % 3]));
  return edges.size();
}

std::vector<float> edge_lengths(const FaceModel& m) {
  std::vector<float> lengths;
  for (const Triangle& t : m.triangles)
    for (int c = 0; c < 3; ++c) {
      const Eigen::Map<const Eigen::Vector3f> p(m.mean.data() + 3 * t[c]),
          q(m.mean.data() + 3 * t[(c + 1) % 3]);
      lengths.push_back((p - q).norm());  // interior edges twice: fine for percentiles
    }
  return lengths;
}

float longest_edge(const FaceModel& m) {
  const std::vector<float> lengths = edge_lengths(m);
  return *std::max_element(lengths.begin(), lengths.end());
}

// Rotated so that the smallest index comes first (keeps the orientation).
Triangle canonical(Triangle t) {
  std::rotate(t.begin(), std::min_element(t.begin(), t.end()), t.end());
  return t;
}

// One level of OpenMesh's LoopT on the mean of `m` equals one level of subdivide(): same vertex
// numbering (vertex i stays i, edge e becomes V + e), positions and triangles.
void expect_matches_openmesh(const FaceModel& m) {
  RefMesh ref;
  for (std::size_t i = 0; i < m.vertex_count; ++i)
    ref.add_vertex(RefMesh::Point(m.mean[3 * i], m.mean[3 * i + 1], m.mean[3 * i + 2]));
  const auto handle = [](std::uint32_t v) { return RefMesh::VertexHandle(static_cast<int>(v)); };
  for (const Triangle& t : m.triangles)
    ASSERT_TRUE(ref.add_face(handle(t[0]), handle(t[1]), handle(t[2])).is_valid());
  OpenMesh::Subdivider::Uniform::LoopT<RefMesh, double> loop;
  loop.attach(ref);
  loop(1);
  loop.detach();
  const FaceModel s = subdivide(m, 1, 0.0f);
  ASSERT_EQ(s.vertex_count, ref.n_vertices());
  ASSERT_EQ(s.triangles.size(), ref.n_faces());
  double worst = 0.0;
  for (const auto vh : ref.vertices()) {
    const auto p = ref.point(vh);
    for (int c = 0; c < 3; ++c)
      worst = std::max(worst, std::abs(p[c] - s.mean[3 * static_cast<std::size_t>(vh.idx()) + c]));
  }
  EXPECT_LT(worst, 1e-4) << m.name;
  std::set<Triangle> expected, actual;
  for (const auto fh : ref.faces()) {
    Triangle t{};
    int c = 0;
    for (const auto vh : ref.fv_range(fh)) t[c++] = static_cast<std::uint32_t>(vh.idx());
    expected.insert(canonical(t));
  }
  for (const Triangle& t : s.triangles) actual.insert(canonical(t));
  EXPECT_EQ(actual, expected) << m.name;
}

TEST(Subdivide, MatchesOpenMeshLoop) {
  const FaceModel m = builtin_face_model();
  expect_matches_openmesh(m);
  expect_matches_openmesh(subdivide(m, 1, 0.0f));  // the second level, from our own numbering
  expect_matches_openmesh(plane(6, 5, 0.2f, 0.1f, 0.0f));
  const fs::path sfm = mpuface::testing::sfm3448_dir();
  if (fs::exists(sfm)) expect_matches_openmesh(load_fmm(sfm));
}

TEST(Subdivide, CountsAndIndices) {
  auto t0 = std::chrono::steady_clock::now();
  const FaceModel m = builtin_face_model();
  const double build_ms = ms_since(t0);
  const FaceModel s = subdivide(m, 1, 0.0f);
  EXPECT_EQ(s.vertex_count, m.vertex_count + edge_count(m.triangles));
  EXPECT_EQ(s.triangles.size(), 4 * m.triangles.size());
  EXPECT_EQ(s.identity_names, m.identity_names);
  EXPECT_EQ(s.identity.size(), s.identity_modes() * s.vertex_count * 3);
  EXPECT_EQ(s.expressions.size(), s.expression_count() * s.vertex_count * 3);
  EXPECT_EQ(s.landmarks, m.landmarks);
  // Original vertices keep their indices: smoothing moves each of them only a little.
  float moved = 0.0f;
  for (std::size_t i = 0; i < m.vertex_count * 3; ++i)
    moved = std::max(moved, std::abs(s.mean[i] - m.mean[i]));
  EXPECT_LT(moved, 3.0f);
  std::uint32_t highest = 0;
  for (std::uint32_t i = 0; i < s.vertex_count; ++i)
    if (s.mean[3 * i + 2] > s.mean[3 * highest + 2]) highest = i;
  EXPECT_EQ(highest, s.landmarks.at("nose_tip"));
  t0 = std::chrono::steady_clock::now();
  const FaceModel s2 = subdivide(m, 2, 0.0f);
  const double sub_ms = ms_since(t0);
  std::printf(
      "builtin: built in %.0f ms; %zu -> %zu -> %zu vertices in %.0f ms, longest edge %.2f -> "
      "%.2f mm; instantiate %.1f ms\n",
      build_ms, m.vertex_count, s.vertex_count, s2.vertex_count, sub_ms, longest_edge(m),
      longest_edge(s2), instantiate_ms(s2));
}

void expect_linear(const FaceModel& m) {
  const FaceModel s = subdivide(m, 2, 0.0f);
  std::vector<float> id(m.identity_modes()), ex(m.expression_count());
  for (std::size_t k = 0; k < id.size(); ++k) id[k] = std::sin(1.7f * static_cast<float>(k)) * 2.0f;
  for (std::size_t e = 0; e < ex.size(); ++e) ex[e] = 0.5f + 0.4f * std::cos(static_cast<float>(e));
  const FaceModel direct = subdivide(shape_only(m, instantiate(m, id, ex)), 2, 0.0f);
  const FaceMesh via_model = instantiate(s, id, ex);
  ASSERT_EQ(direct.vertex_count, via_model.vertices.size());
  float worst = 0.0f;
  for (std::size_t i = 0; i < direct.vertex_count; ++i)
    for (int c = 0; c < 3; ++c)
      worst = std::max(worst, std::abs(direct.mean[3 * i + c] - via_model.vertices[i][c]));
  EXPECT_LT(worst, 1e-4f) << m.name;
  EXPECT_EQ(direct.triangles, via_model.triangles);
}

TEST(Subdivide, LinearInTheCoefficientsBuiltin) {
  expect_linear(builtin_face_model());
}

TEST(Subdivide, LinearInTheCoefficientsSfm3448) {
  const fs::path sfm = mpuface::testing::sfm3448_dir();
  if (!fs::exists(sfm)) GTEST_SKIP() << "sfm3448 not found at " << sfm << "; skipping";
  expect_linear(load_fmm(sfm));
}

TEST(Subdivide, Sfm3448TwoLevels) {
  if (!fs::exists(mpuface::testing::sfm3448_dir()))
    GTEST_SKIP() << "sfm3448 not found at " << mpuface::testing::sfm3448_dir() << "; skipping";
  const FaceModel m = load_fmm(mpuface::testing::sfm3448_dir());
  auto t0 = std::chrono::steady_clock::now();
  const FaceModel s = subdivide(m, 2, 1.5f);
  const double sub_ms = ms_since(t0);
  EXPECT_EQ(s.vertex_count, 54208u);  // 3448 + 10184 edges, then 13632 + 40576 edges
  EXPECT_EQ(s.triangles.size(), 16u * 6736);
  // Edges halve per level: 3.8 mm on average before, 0.9 mm after; the longest ones lie on the
  // far sides of the face, away from a frontal scanner.
  std::vector<float> lengths = edge_lengths(s);
  std::sort(lengths.begin(), lengths.end());
  const float longest = lengths.back(), p90 = lengths[lengths.size() * 9 / 10];
  EXPECT_LT(longest, 4.0f);
  EXPECT_LT(p90, 1.6f);
  const double inst_ms = instantiate_ms(s);
  std::printf(
      "sfm3448: %zu -> %zu vertices in %.0f ms, longest edge %.2f -> %.2f mm (90%% <= %.2f mm); "
      "instantiate %.1f ms\n",
      m.vertex_count, s.vertex_count, sub_ms, longest_edge(m), longest, p90, inst_ms);
}

TEST(Subdivide, PlanesStayPlanar) {
  for (const float slope : {0.0f, 0.4f}) {
    const FaceModel s = subdivide(plane(9, 7, slope, -0.5f * slope, 3.0f), 2, 0.0f);
    EXPECT_EQ(s.vertex_count, 33u * 25u);
    float worst = 0.0f, min_x = 1e9f, max_x = -1e9f;
    for (std::size_t i = 0; i < s.vertex_count; ++i) {
      const float x = s.mean[3 * i], y = s.mean[3 * i + 1], z = s.mean[3 * i + 2];
      worst = std::max(worst, std::abs(z - (slope * x - 0.5f * slope * y + 3.0f)));
      min_x = std::min(min_x, x);
      max_x = std::max(max_x, x);
    }
    EXPECT_LT(worst, 1e-4f);
    // Boundary rules keep the rectangle's straight sides where they were.
    EXPECT_NEAR(min_x, 0.0f, 1e-4f);
    EXPECT_NEAR(max_x, 32.0f, 1e-4f);
  }
}

TEST(Subdivide, StopsEarlyAndRejectsBadInput) {
  const FaceModel m = plane(5, 5, 0.0f, 0.0f, 0.0f);  // longest edge 4 * sqrt(2)
  EXPECT_EQ(subdivide(m, 5, 10.0f).vertex_count, m.vertex_count);
  EXPECT_EQ(subdivide(m, 5, 4.0f).vertex_count, 81u);  // one level: 2.83 mm <= 4 mm
  EXPECT_EQ(subdivide(m, 0, 0.0f).mean, m.mean);
  FaceModel bad = m;
  bad.triangles.push_back({0, 1, 6});  // a third triangle on edge (0, 1)
  expect_error([&] { subdivide(bad, 1, 0.0f); }, ErrorKind::kParse, "non-manifold");
  expect_error([&] { subdivide(m, -1, 0.0f); }, ErrorKind::kUsage, "max_levels");
}

}  // namespace
}  // namespace mpuface::synth
