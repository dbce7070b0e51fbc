// EmbreeMesh::ray (embree_mesh.hpp): where the line through a probe point along its normal meets
// the gallery mesh, the mesh analogue of Hu & Liu's adaptive correspondence y = p - f(p) n (2013,
// Sect. 2.3, eq. 6): on the implicit, f(p) is the signed distance along n to the zero set; on a
// mesh, the nearer of the two intersections along +n and -n. Embree rays start at t = 0, so the
// line is two rays; the second is cut at the first one's hit, so it only reports a nearer one.
#include <cmath>

#include "embree/embree_mesh_data.hpp"

namespace mpuface {

Correspondence EmbreeMesh::ray(const Eigen::Vector3d& p, const Eigen::Vector3d& d,
                               double radius) const {
  const Data& mesh = *data_;
  const double len = d.norm();
  if (mesh.scene == nullptr || !(radius >= 0) || !p.allFinite() || !(len > 1e-12) ||
      !std::isfinite(len)) {
    return {};
  }
  const Eigen::Vector3d u = d / len;
  RTCIntersectContext context;  // per call: thread-safe on the committed scene
  rtcInitIntersectContext(&context);
  float tfar = static_cast<float>(radius);
  unsigned int prim = RTC_INVALID_GEOMETRY_ID;
  float bu = 0.0f, bv = 0.0f;
  for (const double sign : {1.0, -1.0}) {
    RTCRayHit rh{};
    rh.ray.org_x = static_cast<float>(p.x());
    rh.ray.org_y = static_cast<float>(p.y());
    rh.ray.org_z = static_cast<float>(p.z());
    rh.ray.dir_x = static_cast<float>(sign * u.x());
    rh.ray.dir_y = static_cast<float>(sign * u.y());
    rh.ray.dir_z = static_cast<float>(sign * u.z());
    rh.ray.tnear = 0.0f;
    rh.ray.tfar = tfar;
    rh.ray.mask = ~0u;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(mesh.scene, &context, &rh);
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) continue;
    prim = rh.hit.primID;
    bu = rh.hit.u;
    bv = rh.hit.v;
    tfar = rh.ray.tfar;  // the -n ray only looks nearer than the +n hit
  }
  if (prim == RTC_INVALID_GEOMETRY_ID) return {};
  // Embree finds the triangle; where on it is recomputed in double. Its float rays (origin and
  // direction rounded, float intersection) place the hit up to 1e-5 mm off the double line for
  // |cos| >= 0.2 and 5e-3 mm at grazing angles (measured, 20 mm rays); the line's intersection
  // with the triangle's plane,
  // t = (v0 - p) . f / (u . f), is exact to double rounding. Only at grazing angles, where that
  // is ill-conditioned too, Embree's barycentrics stand (y = (1 - u - v) v0 + u v1 + v v2).
  const std::array<Eigen::Vector3d, 3> v = mesh.corners(prim);
  const Eigen::Vector3d e1 = v[1] - v[0], e2 = v[2] - v[0], f = e1.cross(e2);
  const double cos_f = u.dot(f);
  if (!(std::abs(cos_f) > 1e-3 * f.norm())) {
    return mesh.at(p, prim, Eigen::Vector3d(1.0 - bu - bv, bu, bv));
  }
  const Eigen::Vector3d y = p + ((v[0] - p).dot(f) / cos_f) * u, r = y - v[0];
  const double ff = f.squaredNorm();
  const double w1 = r.cross(e2).dot(f) / ff,
               w2 = e1.cross(r).dot(f) / ff;  // y = v0 + w1 e1 + w2 e2
  return mesh.at(p, prim, Eigen::Vector3d(1.0 - w1 - w2, w1, w2));
}

}  // namespace mpuface
