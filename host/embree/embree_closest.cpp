// EmbreeMesh::closest (embree_mesh.hpp): the closest point on the gallery mesh by rtcPointQuery.
// Embree walks its BVH with a sphere around the query point and calls back for every triangle the
// sphere reaches; the callback computes the triangle's closest point (Ericson, Real-Time Collision
// Detection, 2005, Sect. 5.1.5) and shrinks the sphere to the best distance so far, so the walk
// prunes everything farther (the pattern of Embree's closest_point tutorial).
#include <cmath>
#include <limits>

#include "embree/embree_mesh_data.hpp"

namespace mpuface {
namespace {

constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();

struct TrianglePoint {
  Eigen::Vector3d point;
  Eigen::Vector3d weights;  // barycentric (a, b, c)
};

// Ericson 5.1.5, ClosestPtPointTriangle: find the Voronoi region of the triangle (3 vertices,
// 3 edges, the face) that p projects into, from the signs of six dot products, then project onto
// that feature. Double precision: the face region divides by va + vb + vc, twice the squared
// area, which is why zero-area triangles are not in the scene (embree_mesh.hpp).
TrianglePoint closest_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                  const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return {a, {1, 0, 0}};  // vertex region a
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return {b, {0, 1, 0}};  // vertex region b
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {  // edge region ab
    const double v = d1 / (d1 - d3);
    return {a + v * ab, {1 - v, v, 0}};
  }
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return {c, {0, 0, 1}};  // vertex region c
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {  // edge region ac
    const double w = d2 / (d2 - d6);
    return {a + w * ac, {1 - w, 0, w}};
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0) {  // edge region bc
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return {b + w * (c - b), {0, 1 - w, w}};
  }
  const double denom = 1 / (va + vb + vc);  // face region: barycentrics from the areas
  const double v = vb * denom, w = vc * denom;
  return {a + v * ab + w * ac, {1 - v - w, v, w}};
}

// The state of one query, passed to the callback as Embree's user pointer. It carries the mesh
// arrays itself: Embree's API getters (rtcGetGeometry...) must not be called from inside the
// callback (Embree issue #515).
struct ClosestQuery {
  const EmbreeMesh::Data* mesh;
  Eigen::Vector3d p;   // the query point in double (Embree sees it rounded to float)
  double slack = 0;    // |p - float(p)|: how much nearer Embree may think a triangle is
  double best_d2 = 0;  // squared distance of the best point so far (starts at radius^2)
  std::uint32_t best = kNone;
  Eigen::Vector3d weights = Eigen::Vector3d::Zero();
};

bool on_triangle(RTCPointQueryFunctionArguments* args) {
  auto* q = static_cast<ClosestQuery*>(args->userPtr);
  const std::array<Eigen::Vector3d, 3> v = q->mesh->corners(args->primID);
  const TrianglePoint c = closest_on_triangle(q->p, v[0], v[1], v[2]);
  const double d2 = (q->p - c.point).squaredNorm();
  // Ties (a shared edge or vertex, and a spatial split visiting a triangle twice) go to the
  // lowest triangle index, so the answer does not depend on the BVH's visiting order.
  if (!(d2 < q->best_d2 || (d2 == q->best_d2 && args->primID < q->best))) return false;
  q->best_d2 = d2;
  q->best = args->primID;
  q->weights = c.weights;
  // Shrink the sphere (never grow it: Embree's contract), rounded up, by the float slack.
  const float r = std::nextafter(static_cast<float>(std::sqrt(d2) + q->slack),
                                 std::numeric_limits<float>::infinity());
  if (r < args->query->radius) args->query->radius = r;
  return true;
}

// One rtcPointQuery within `radius`: the best triangle and its closest point's weights.
void query_within(const EmbreeMesh::Data& d, ClosestQuery& q, double radius) {
  RTCPointQuery query;
  query.x = static_cast<float>(q.p.x());
  query.y = static_cast<float>(q.p.y());
  query.z = static_cast<float>(q.p.z());
  query.time = 0.0f;
  q.slack = (q.p - Eigen::Vector3d(query.x, query.y, query.z)).norm();
  query.radius =
      std::nextafter(static_cast<float>(radius + q.slack), std::numeric_limits<float>::infinity());
  q.best_d2 = radius * radius;
  q.best = kNone;
  RTCPointQueryContext context;  // per call: thread-safe on the committed scene
  rtcInitPointQueryContext(&context);
  rtcPointQuery(d.scene, &query, &context, &on_triangle, &q);
}

}  // namespace

Correspondence EmbreeMesh::closest(const Eigen::Vector3d& p, double radius) const {
  const Data& d = *data_;
  if (d.scene == nullptr || !(radius >= 0) || !p.allFinite()) return {};
  // Embree's traversal is not nearest-first, so a wide sphere visits many triangles before the
  // callback shrinks it: searching kFirstRadiusMm first, then the whole radius only when that
  // finds nothing, gives the same answer (the closest point within the small sphere is the
  // closest overall) in 0.81x the time near convergence and the same time at the start of ICP
  // (a face probe, 10 mm radius: 764 vs 944 ns and 3.53 vs 3.44 us a query, CPU time,
  // BM_EmbreeCorrespondence/embree_closest/1 and /0 in bench/embree_match_bench.cpp).
  constexpr double kFirstRadiusMm = 1.0;
  ClosestQuery q{&d, p};
  if (radius > kFirstRadiusMm) query_within(d, q, kFirstRadiusMm);
  if (q.best == kNone) query_within(d, q, radius);
  if (q.best == kNone) return {};  // nothing within the radius
  return d.at(p, q.best, q.weights);
}

}  // namespace mpuface
