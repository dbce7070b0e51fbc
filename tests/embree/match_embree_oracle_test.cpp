// EmbreeMesh's two queries (host/match/embree_mesh.hpp) against brute force over every triangle:
// the closest point (plane projection or the nearest edge, not Ericson's regions) and the line
// intersection (Moller-Trumbore along both directions), on one triangle, a tetrahedron with
// degenerate triangles, a tessellated sphere and a face's registered scan; points beyond the
// radius, all-degenerate meshes and bad meshes.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>

#include "embree/embree_mesh.hpp"
#include "enroll/enroll.hpp"
#include "enrolled_face.hpp"
#include "test_util.hpp"

namespace mpuface {

// The enrolled built-in face, built once for both Embree test files (match_embree_test.cpp).

namespace {

using Vec = Eigen::Vector3d;
constexpr double kInf = std::numeric_limits<double>::infinity();

Vec vtx(const Scan& m, std::uint32_t i) {
  return m.points[i].cast<double>();
}

// What brute force finds: the best |p - y| and every answer (y, n) that achieves it (ties: a
// point over a shared edge or vertex, whose face normals differ), with n interpolated as
// EmbreeMesh documents; `doubtful`: a hit on an edge, at a grazing angle or on the radius, where
// float and double may disagree about there being one at all.
struct Ref {
  bool valid = false;
  double t = kInf;  // |p - y| (closest), or the ray parameter |t|
  std::vector<std::pair<Vec, Vec>> answers;
  bool doubtful = false;
};

Vec normal_at(const Scan& m, const Triangle& t, const Vec& y) {
  const Vec a = vtx(m, t[0]), b = vtx(m, t[1]), c = vtx(m, t[2]);
  const Vec f = (b - a).cross(c - a);
  if (m.normals.empty()) return f.normalized();
  const Vec w((c - b).cross(y - b).dot(f), (a - c).cross(y - c).dot(f), 0.0);
  const double wa = w[0] / f.squaredNorm(), wb = w[1] / f.squaredNorm();
  const Vec n = wa * m.normals[t[0]].cast<double>() + wb * m.normals[t[1]].cast<double>() +
                (1 - wa - wb) * m.normals[t[2]].cast<double>();
  return n.norm() > 1e-6 ? n.normalized() : f.normalized();
}

Vec on_segment(const Vec& p, const Vec& a, const Vec& b) {
  const double s = std::clamp((p - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
  return a + s * (b - a);
}

// Projection onto the plane when it falls inside, else the nearest of the three edges.
Vec on_triangle(const Vec& p, const Vec& a, const Vec& b, const Vec& c) {
  const Vec f = (b - a).cross(c - a);
  const Vec q = p - (p - a).dot(f) / f.squaredNorm() * f;
  if ((b - a).cross(q - a).dot(f) >= 0 && (c - b).cross(q - b).dot(f) >= 0 &&
      (a - c).cross(q - c).dot(f) >= 0) {
    return q;
  }
  Vec best = on_segment(p, a, b);
  for (const Vec& e : {on_segment(p, b, c), on_segment(p, c, a)}) {
    if ((p - e).squaredNorm() < (p - best).squaredNorm()) best = e;
  }
  return best;
}

// Candidate(triangle) -> {t, y, doubtful}, t = kInf for none.
template <typename Candidate>
Ref brute_force(const Scan& m, double radius, Candidate&& candidate) {
  Ref r;
  std::vector<std::tuple<double, Vec, Vec, bool>> near;  // within the radius (and a margin)
  for (const Triangle& t : m.triangles) {
    if (degenerate_triangle(vtx(m, t[0]), vtx(m, t[1]), vtx(m, t[2]))) continue;
    const auto [d, y, doubtful] = candidate(t);
    if (!(d <= radius + 1e-4)) continue;
    near.emplace_back(d, y, normal_at(m, t, y), doubtful);
    if (d <= radius) r.t = std::min(r.t, d);
  }
  r.valid = r.t <= radius;
  r.doubtful = !near.empty() && r.t > radius - 1e-4;  // on the radius
  for (const auto& [d, y, n, doubtful] : near) {
    if (std::abs(d - r.t) > 1e-5) continue;
    r.answers.emplace_back(y, n);
    r.doubtful |= doubtful;
  }
  return r;
}

Ref closest_ref(const Scan& m, const Vec& p, double radius) {
  return brute_force(m, radius, [&](const Triangle& t) {
    const Vec y = on_triangle(p, vtx(m, t[0]), vtx(m, t[1]), vtx(m, t[2]));
    return std::tuple{(p - y).norm(), y, false};
  });
}

// Moller-Trumbore (1997) along +d and -d at once: |t| of the line's hit.
Ref ray_ref(const Scan& m, const Vec& p, const Vec& d, double radius) {
  return brute_force(m, radius, [&](const Triangle& t) {
    const Vec a = vtx(m, t[0]), e1 = vtx(m, t[1]) - a, e2 = vtx(m, t[2]) - a;
    const Vec h = d.cross(e2), s = p - a, q = s.cross(e1);
    const double det = e1.dot(h);
    const double u = s.dot(h) / det, v = d.dot(q) / det, t_line = e2.dot(q) / det;
    const double margin = std::min({u, v, 1 - u - v});
    if (!(margin > -1e-6)) return std::tuple{kInf, Vec(Vec::Zero()), false};
    const bool doubtful = margin < 1e-6 || std::abs(d.dot(e1.cross(e2).normalized())) < 1e-3;
    return std::tuple{std::abs(t_line), Vec(p + t_line * d), doubtful};
  });
}

// Checks `n` random queries against brute force: the same validity (unless doubtful), the same
// |p - y|, and (y, n, distance) one of the tied answers.
template <typename Query, typename Reference, typename Point>
void expect_oracle(const char* what, int n, unsigned seed, Point&& point, Query&& query,
                   Reference&& reference) {
  std::mt19937 rng(seed);
  int hits = 0, doubtful = 0, ties = 0;
  for (int q = 0; q < n; ++q) {
    const auto [p, d] = point(rng);
    const Correspondence c = query(p, d);
    const Ref r = reference(p, d);
    if (c.valid != r.valid) {
      EXPECT_TRUE(r.doubtful) << what << " query " << q << ": embree " << c.valid
                              << ", brute force " << r.valid << " at " << r.t;
      ++doubtful;
      continue;
    }
    if (!c.valid) continue;
    ++hits;
    ties += r.answers.size() > 1;
    EXPECT_NEAR(c.normal.norm(), 1.0, 1e-9);
    EXPECT_NEAR((p - c.target).norm(), r.t, 1e-4) << what << " query " << q;
    bool found = false;
    for (const auto& [y, ny] : r.answers) {
      found |= (c.target - y).norm() < 1e-4 && (c.normal - ny).norm() < 1e-4 &&
               std::abs(c.distance - (p - y).dot(ny)) < 1e-4;
    }
    EXPECT_TRUE(found) << what << " query " << q << ": y " << c.target.transpose() << ", n "
                       << c.normal.transpose() << " is none of " << r.answers.size()
                       << " brute-force answers";
  }
  std::printf("%s: %d queries, %d hits (%d tied), %d doubtful\n", what, n, hits, ties, doubtful);
  EXPECT_GT(hits, n / 10) << what << ": too few hits to test";
  EXPECT_LE(doubtful, n / 100) << what;
}

Scan one_triangle() {
  Scan m;
  m.points = {{1, 2, 3}, {21, 4, -2}, {6, 18, 5}};
  m.triangles = {{0, 1, 2}};
  return m;
}

// A tetrahedron with vertex normals, and degenerate triangles among its faces: a repeated index
// and two collinear triples.
Scan tetrahedron() {
  Scan m;
  m.points = {{0, 0, 0}, {20, 0, 0}, {0, 20, 0}, {0, 0, 20}, {10, 10, 0}, {5, 5, 0}};
  for (const Eigen::Vector3f& p : m.points)
    m.normals.push_back((p - Eigen::Vector3f(5, 5, 5)).normalized());
  m.triangles = {{0, 2, 1}, {1, 1, 3}, {1, 4, 2}, {0, 1, 3}, {0, 5, 4}, {0, 3, 2}, {1, 2, 3}};
  return m;
}

Scan uv_sphere(int rings, int segments, float radius) {
  Scan m;
  m.points.emplace_back(0, 0, radius);
  for (int i = 1; i < rings; ++i) {
    for (int j = 0; j < segments; ++j) {
      const double th = M_PI * i / rings, ph = 2 * M_PI * j / segments;
      m.points.emplace_back(radius * Eigen::Vector3d(std::sin(th) * std::cos(ph),
                                                     std::sin(th) * std::sin(ph), std::cos(th))
                                         .cast<float>());
    }
  }
  m.points.emplace_back(0, 0, -radius);
  for (const Eigen::Vector3f& p : m.points) m.normals.push_back(p.normalized());
  const auto at = [&](int i, int j) {
    return static_cast<std::uint32_t>(1 + (i - 1) * segments + j % segments);
  };
  const auto last = static_cast<std::uint32_t>(m.points.size() - 1);
  for (int j = 0; j < segments; ++j) {
    m.triangles.push_back({0, at(1, j), at(1, j + 1)});
    m.triangles.push_back({last, at(rings - 1, j + 1), at(rings - 1, j)});
    for (int i = 1; i + 1 < rings; ++i) {
      m.triangles.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
      m.triangles.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
    }
  }
  return m;
}

// Query points in a box around the mesh's points; directions random, or aimed at a random
// point of a random triangle so that most rays hit.
auto sampler(const Scan& m, double spread) {
  return [&m, spread](std::mt19937& rng) {
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const Vec d = Vec(u(rng), u(rng), u(rng)).normalized();
    const Triangle& t = m.triangles[rng() % m.triangles.size()];
    double a = 0.5 * (u(rng) + 1), b = 0.5 * (u(rng) + 1);
    if (a + b > 1) a = 1 - a, b = 1 - b;
    const Vec on = (1 - a - b) * vtx(m, t[0]) + a * vtx(m, t[1]) + b * vtx(m, t[2]);
    const Vec p =
        rng() % 3 == 0 ? on + spread * Vec(u(rng), u(rng), u(rng)) : on + spread * u(rng) * d;
    return std::pair{p, d};
  };
}

void expect_mesh_oracles(const Scan& m, double radius, double spread, int queries, unsigned seed) {
  const EmbreeMesh mesh(m, "oracle mesh");
  const auto closest = [&](const Vec& p, const Vec&) { return mesh.closest(p, radius); };
  const auto closest_bf = [&](const Vec& p, const Vec&) { return closest_ref(m, p, radius); };
  expect_oracle("closest", queries, seed, sampler(m, spread), closest, closest_bf);
  const auto ray = [&](const Vec& p, const Vec& d) { return mesh.ray(p, d, radius); };
  const auto ray_bf = [&](const Vec& p, const Vec& d) { return ray_ref(m, p, d, radius); };
  expect_oracle("ray", queries, seed + 1, sampler(m, spread), ray, ray_bf);
}

TEST(MatchEmbreeOracle, OneTriangle) {
  expect_mesh_oracles(one_triangle(), 1e3, 30, 400, 1);
  expect_mesh_oracles(one_triangle(), 2.0, 4, 400, 2);  // many beyond the radius
}

TEST(MatchEmbreeOracle, TetrahedronWithDegenerateTriangles) {
  const Scan m = tetrahedron();
  EXPECT_EQ(EmbreeMesh(m, "tetrahedron").triangles(), 4u);  // 3 of 7 have zero area
  expect_mesh_oracles(m, 50, 25, 400, 3);
  expect_mesh_oracles(m, 3, 6, 400, 4);
}

TEST(MatchEmbreeOracle, TessellatedSphere) {
  const Scan m = uv_sphere(32, 64, 50);
  EXPECT_EQ(EmbreeMesh(m, "sphere").triangles(), 2u * 64 * 31);
  expect_mesh_oracles(m, 10, 12, 300, 5);
}

TEST(MatchEmbreeOracle, RegisteredFaceScan) {
  const Scan& m = testing::enrolled_face(9, 1, "frontal1").registered;
  ASSERT_GT(m.triangles.size(), 10000u);
  expect_mesh_oracles(m, 10, 12, 200, 6);
  Scan bare = m;  // face normals
  bare.normals.clear();
  expect_mesh_oracles(bare, 10, 12, 100, 7);
}

TEST(MatchEmbreeOracle, DegenerateAndBadMeshes) {
  Scan flat;
  flat.points = {{0, 0, 0}, {1, 1, 1}, {2, 2, 2}, {5, 0, 0}};
  flat.triangles = {{0, 1, 2}, {3, 3, 0}, {1, 1, 1}};  // collinear, repeated corners
  const EmbreeMesh none(flat, "flat");
  EXPECT_EQ(none.triangles(), 0u);
  EXPECT_FALSE(none.closest(Vec(1, 1, 1), 10).valid);
  EXPECT_FALSE(none.ray(Vec(1, 0, 1), Vec(0, 0, 1), 10).valid);
  const EmbreeMesh one(one_triangle(), "one");
  const Vec corner = vtx(one_triangle(), 0), inside = (corner + vtx(one_triangle(), 1)) / 2;
  EXPECT_TRUE(one.closest(corner, 0).valid);  // on the mesh: distance 0 is within radius 0
  EXPECT_FALSE(one.ray(inside + Vec(0, 0, 1), Vec::Zero(), 10).valid);  // no direction
  // 5 mm over the triangle's centroid, along its normal: beyond a 4.9 mm radius, within 5.1 mm.
  const Scan& t = one_triangle();
  const Vec centroid = (vtx(t, 0) + vtx(t, 1) + vtx(t, 2)) / 3;
  const Vec normal = (vtx(t, 1) - vtx(t, 0)).cross(vtx(t, 2) - vtx(t, 0)).normalized();
  for (const Vec& dir : {normal, Vec(-normal)}) {
    EXPECT_FALSE(one.closest(centroid + 5 * dir, 4.9).valid);
    EXPECT_FALSE(one.ray(centroid + 5 * dir, dir, 4.9).valid);
    const Correspondence c = one.closest(centroid + 5 * dir, 5.1),
                         r = one.ray(centroid + 5 * dir, dir, 5.1);
    ASSERT_TRUE(c.valid && r.valid);
    EXPECT_LT((c.target - centroid).norm(), 1e-9);
    EXPECT_LT((r.target - centroid).norm(), 1e-6);
    EXPECT_NEAR(c.distance, 5 * dir.dot(normal), 1e-9);  // signed: + over the face, - under it
    EXPECT_NEAR(r.distance, 5 * dir.dot(normal), 1e-6);
  }
  EXPECT_FALSE(one.closest(Vec(kInf, 0, 0), 10).valid);
  EXPECT_FALSE(one.closest(inside, -1).valid);
  Scan bad = one_triangle();
  bad.triangles.push_back({0, 1, 3});
  testing::expect_error([&] { EmbreeMesh(bad, "bad mesh"); }, ErrorKind::kUsage,
                        "bad mesh: triangle 1 references vertex 3 of 3");
  bad = one_triangle();
  bad.normals.resize(2);
  testing::expect_error([&] { EmbreeMesh(bad, "bad normals"); }, ErrorKind::kUsage,
                        "bad normals: 2 normals for 3 points");
  bad = one_triangle();
  bad.points[1].x() = std::numeric_limits<float>::quiet_NaN();
  testing::expect_error([&] { EmbreeMesh(bad, "nan"); }, ErrorKind::kUsage,
                        "nan: triangle 0 has a non-finite vertex");
}

}  // namespace
}  // namespace mpuface
