// Loop subdivision of a whole morphable model. The Loop weights depend only on connectivity, so
// each level is built once as a sparse linear operator (new vertex = weighted sum of old ones)
// from an OpenMesh TriMesh, with exactly the rules of OpenMesh's Uniform::LoopT: interior vertex
// (1 - alpha) p + alpha/n sum q with alpha = (40 - (3 + 2 cos(2 pi / n))^2) / 64, boundary vertex
// (q_l + 6 p + q_r) / 8, interior edge (3 a + 3 b + c + d) / 8, boundary edge (a + b) / 2. The
// operator is then applied to the mean and to every mode. Vertex i < V stays vertex i, edge e
// becomes vertex V + e (OpenMesh's edge order, as LoopT numbers them).
#include <algorithm>
#include <cmath>
#include <numbers>

#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>

#include "mpuface/error.hpp"
#include "synth/face_model.hpp"

namespace mpuface::synth {
namespace {

using Mesh = OpenMesh::TriMesh_ArrayKernelT<>;

// One level: row i of the new vertices is sum over [offsets[i], offsets[i+1]) of weight * old.
struct LoopLevel {
  std::size_t old_count = 0;
  std::vector<std::uint32_t> offsets{0};
  std::vector<std::uint32_t> columns;
  std::vector<float> weights;
  std::vector<Triangle> triangles;

  std::size_t new_count() const { return offsets.size() - 1; }
  void add(std::uint32_t column, double weight) {
    columns.push_back(column);
    weights.push_back(static_cast<float>(weight));
  }
  void end_row() { offsets.push_back(static_cast<std::uint32_t>(columns.size())); }
};

// The mesh as OpenMesh's half-edge structure (positions are not needed: the level is weights).
Mesh half_edge_mesh(std::size_t vertex_count, const std::vector<Triangle>& triangles) {
  Mesh mesh;
  mesh.reserve(vertex_count, 3 * triangles.size(), triangles.size());
  for (std::size_t i = 0; i < vertex_count; ++i) mesh.add_vertex(Mesh::Point(0, 0, 0));
  for (std::size_t t = 0; t < triangles.size(); ++t) {
    const Triangle& tri = triangles[t];
    const auto face = mesh.add_face(Mesh::VertexHandle(static_cast<int>(tri[0])),
                                    Mesh::VertexHandle(static_cast<int>(tri[1])),
                                    Mesh::VertexHandle(static_cast<int>(tri[2])));
    if (!face.is_valid())
      throw Error(ErrorKind::kParse,
                  "subdivide: triangle " + std::to_string(t) + " makes the mesh non-manifold");
  }
  return mesh;
}

// Loop's vertex rule (Loop 1987): a boundary vertex 3/4 itself and 1/8 each boundary neighbour,
// an interior one 1 - alpha itself and alpha / valence each neighbour.
void vertex_rows(const Mesh& mesh, LoopLevel& level) {
  for (const auto vh : mesh.vertices()) {
    const auto self = static_cast<std::uint32_t>(vh.idx());
    if (mesh.is_boundary(vh)) {
      const auto out = mesh.halfedge_handle(vh);
      if (!out.is_valid()) {  // isolated vertex: kept where it is
        level.add(self, 1.0);
      } else {
        level.add(self, 0.75);
        level.add(static_cast<std::uint32_t>(mesh.to_vertex_handle(out).idx()), 0.125);
        level.add(static_cast<std::uint32_t>(
                      mesh.from_vertex_handle(mesh.prev_halfedge_handle(out)).idx()),
                  0.125);
      }
    } else {
      std::size_t valence = 0;
      for (const auto vv : mesh.vv_range(vh)) {
        (void)vv;
        ++valence;
      }
      const double t = 3.0 + 2.0 * std::cos(2.0 * std::numbers::pi / static_cast<double>(valence));
      const double alpha = (40.0 - t * t) / 64.0;
      level.add(self, 1.0 - alpha);
      for (const auto vv : mesh.vv_range(vh))
        level.add(static_cast<std::uint32_t>(vv.idx()), alpha / static_cast<double>(valence));
    }
    level.end_row();
  }
}

// Loop's edge rule: a boundary edge's midpoint, an interior edge 3/8 each end and 1/8 each
// opposite vertex.
void edge_rows(const Mesh& mesh, LoopLevel& level) {
  for (const auto eh : mesh.edges()) {
    const auto h0 = mesh.halfedge_handle(eh, 0);
    const auto h1 = mesh.halfedge_handle(eh, 1);
    const auto a = static_cast<std::uint32_t>(mesh.to_vertex_handle(h0).idx());
    const auto b = static_cast<std::uint32_t>(mesh.to_vertex_handle(h1).idx());
    if (mesh.is_boundary(eh)) {
      level.add(a, 0.5);
      level.add(b, 0.5);
    } else {
      level.add(a, 0.375);
      level.add(b, 0.375);
      level.add(
          static_cast<std::uint32_t>(mesh.to_vertex_handle(mesh.next_halfedge_handle(h0)).idx()),
          0.125);
      level.add(
          static_cast<std::uint32_t>(mesh.to_vertex_handle(mesh.next_halfedge_handle(h1)).idx()),
          0.125);
    }
    level.end_row();
  }
}

LoopLevel build_level(std::size_t vertex_count, const std::vector<Triangle>& triangles) {
  const Mesh mesh = half_edge_mesh(vertex_count, triangles);
  LoopLevel level;
  level.old_count = vertex_count;
  vertex_rows(mesh, level);
  edge_rows(mesh, level);

  // Each triangle (a, b, c) becomes four, keeping its orientation.
  const auto mid = [&](std::uint32_t a, std::uint32_t b) {
    const auto h = mesh.find_halfedge(Mesh::VertexHandle(static_cast<int>(a)),
                                      Mesh::VertexHandle(static_cast<int>(b)));
    return static_cast<std::uint32_t>(vertex_count +
                                      static_cast<std::size_t>(mesh.edge_handle(h).idx()));
  };
  level.triangles.reserve(4 * triangles.size());
  for (const Triangle& tri : triangles) {
    const std::uint32_t ab = mid(tri[0], tri[1]), bc = mid(tri[1], tri[2]),
                        ca = mid(tri[2], tri[0]);
    level.triangles.push_back({tri[0], ab, ca});
    level.triangles.push_back({tri[1], bc, ab});
    level.triangles.push_back({tri[2], ca, bc});
    level.triangles.push_back({ab, bc, ca});
  }
  return level;
}

// Applies `level` to `count` stacked V x 3 arrays.
std::vector<float> apply(const LoopLevel& level, const std::vector<float>& in, std::size_t count) {
  const std::size_t old_n = level.old_count * 3, new_n = level.new_count() * 3;
  std::vector<float> out(count * new_n);
  const auto rows = static_cast<std::ptrdiff_t>(level.new_count());
  const auto arrays = static_cast<std::ptrdiff_t>(count);
#pragma omp parallel for collapse(2) schedule(static)
  for (std::ptrdiff_t m = 0; m < arrays; ++m) {
    for (std::ptrdiff_t r = 0; r < rows; r += 1024) {
      const float* src = in.data() + static_cast<std::size_t>(m) * old_n;
      float* dst = out.data() + static_cast<std::size_t>(m) * new_n;
      for (std::ptrdiff_t i = r; i < std::min(r + 1024, rows); ++i) {
        double x = 0, y = 0, z = 0;
        for (std::uint32_t j = level.offsets[i]; j < level.offsets[i + 1]; ++j) {
          const float* p = src + 3 * static_cast<std::size_t>(level.columns[j]);
          const double w = level.weights[j];
          x += w * p[0];
          y += w * p[1];
          z += w * p[2];
        }
        dst[3 * i] = static_cast<float>(x);
        dst[3 * i + 1] = static_cast<float>(y);
        dst[3 * i + 2] = static_cast<float>(z);
      }
    }
  }
  return out;
}

float longest_edge(const std::vector<float>& mean, const std::vector<Triangle>& triangles) {
  float longest = 0.0f;
  for (const Triangle& tri : triangles) {
    for (int c = 0; c < 3; ++c) {
      const float* p = mean.data() + 3 * static_cast<std::size_t>(tri[c]);
      const float* q = mean.data() + 3 * static_cast<std::size_t>(tri[(c + 1) % 3]);
      const float d2 = (p[0] - q[0]) * (p[0] - q[0]) + (p[1] - q[1]) * (p[1] - q[1]) +
                       (p[2] - q[2]) * (p[2] - q[2]);
      longest = std::max(longest, d2);
    }
  }
  return std::sqrt(longest);
}

}  // namespace

FaceModel subdivide(const FaceModel& model, int max_levels, float max_edge_mm) {
  if (max_levels < 0) throw Error(ErrorKind::kUsage, "subdivide: max_levels must be >= 0");
  const std::size_t n = model.vertex_count * 3;
  if (model.mean.size() != n || model.identity.size() != model.identity_modes() * n ||
      model.expressions.size() != model.expression_count() * n)
    throw Error(ErrorKind::kInternal, "face model '" + model.name + "': inconsistent arrays");
  for (const Triangle& tri : model.triangles)
    for (std::uint32_t v : tri)
      if (v >= model.vertex_count)
        throw Error(ErrorKind::kInternal, "face model '" + model.name + "': bad triangle");

  FaceModel result = model;
  for (int l = 0; l < max_levels; ++l) {
    if (longest_edge(result.mean, result.triangles) <= max_edge_mm) break;
    LoopLevel level = build_level(result.vertex_count, result.triangles);
    result.mean = apply(level, result.mean, 1);
    result.identity = apply(level, result.identity, result.identity_modes());
    result.expressions = apply(level, result.expressions, result.expression_count());
    result.triangles = std::move(level.triangles);
    result.vertex_count = level.new_count();
  }
  return result;
}

}  // namespace mpuface::synth
