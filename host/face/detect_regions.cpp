// HK regions and the landmark candidates of the detector (spec Sect. 3, "Detection recipe").
#include <algorithm>
#include <cmath>

#include "face/detect_parts.hpp"
#include "mpuface/error.hpp"

namespace mpuface::landmarks_detail {

std::vector<Region> hk_regions(const std::vector<SurfaceSample>& samples, HkClass type,
                               float link_mm, float spacing_mm) {
  std::vector<std::uint32_t> ids;
  std::vector<Eigen::Vector3f> pts;
  for (std::uint32_t i = 0; i < samples.size(); ++i) {
    if (samples[i].ok && samples[i].hk == type) {
      ids.push_back(i);
      pts.push_back(samples[i].position);
    }
  }
  std::vector<Region> regions;
  if (pts.empty()) return regions;
  const KdTree tree(pts);
  std::vector<char> seen(pts.size(), 0);
  std::vector<std::uint32_t> stack, near;
  for (std::uint32_t seed = 0; seed < pts.size(); ++seed) {
    if (seen[seed]) continue;
    Region r;
    seen[seed] = 1;
    stack.assign(1, seed);
    while (!stack.empty()) {
      const std::uint32_t at = stack.back();
      stack.pop_back();
      r.members.push_back(ids[at]);
      r.mean_k += samples[ids[at]].gauss;
      tree.radius(pts[at], link_mm, near);
      for (const std::uint32_t n : near) {
        if (!seen[n]) {
          seen[n] = 1;
          stack.push_back(n);
        }
      }
    }
    r.mean_k /= static_cast<double>(r.members.size());
    r.area_mm2 = static_cast<double>(r.members.size()) * spacing_mm * spacing_mm;
    regions.push_back(std::move(r));
  }
  return regions;
}

Eigen::Vector3d forward_axis(const Scan& clean) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3f& n : clean.normals) sum += n.cast<double>();
  if (sum.norm() < 1e-9) return Eigen::Vector3d::UnitZ();
  return sum.normalized();
}

std::vector<NoseCandidate> nose_candidates(const std::vector<SurfaceSample>& coarse,
                                           const std::vector<SurfaceSample>& fine,
                                           const Eigen::Vector3d& forward,
                                           const LandmarkSettings& s) {
  const float link = 1.5f * s.sample_spacing_mm;
  std::vector<NoseCandidate> out;
  for (const Region& r :
       hk_regions(coarse, HkClass::kConvexElliptical, link, s.sample_spacing_mm)) {
    if (r.area_mm2 < s.min_nose_area_mm2) continue;
    // Spec step 1: the region's most protruding point along the face's forward axis.
    const SurfaceSample* top = nullptr;
    for (const std::uint32_t m : r.members) {
      if (!top || coarse[m].position.cast<double>().dot(forward) >
                      top->position.cast<double>().dot(forward)) {
        top = &coarse[m];
      }
    }
    NoseCandidate c;
    c.position = refine_nose(fine, top->position.cast<double>(), forward, s.nose_refine_mm);
    c.score = c.position.dot(forward);
    c.mass = r.area_mm2 * r.mean_k;
    out.push_back(c);
  }
  std::sort(out.begin(), out.end(),
            [](const NoseCandidate& a, const NoseCandidate& b) { return a.score > b.score; });
  // A peak far behind the most protruding one is not the nose (chin, cheek, brow).
  while (!out.empty() && out.back().score < out.front().score - s.nose_protrusion_gap_mm) {
    out.pop_back();
  }
  if (out.size() > static_cast<std::size_t>(s.nose_candidates)) out.resize(s.nose_candidates);
  return out;
}

Eigen::Vector3d refine_nose(const std::vector<SurfaceSample>& fine, const Eigen::Vector3d& nose,
                            const Eigen::Vector3d& out_of_face, float radius_mm) {
  // Spec step 1, refinement at L2: the greatest protrusion among the peak samples close by.
  const SurfaceSample* best = nullptr;
  double best_z = -1e300;
  for (const SurfaceSample& f : fine) {
    if (!f.ok || f.hk != HkClass::kConvexElliptical) continue;
    const Eigen::Vector3d p = f.position.cast<double>();
    if ((p - nose).squaredNorm() > double(radius_mm) * radius_mm) continue;
    if (p.dot(out_of_face) > best_z) {
      best_z = p.dot(out_of_face);
      best = &f;
    }
  }
  return best ? best->position.cast<double>() : nose;
}

std::vector<EyePit> eye_pits(const std::vector<SurfaceSample>& fine,
                             const std::vector<char>& supported, const Eigen::Vector3d& nose,
                             const LandmarkSettings& s) {
  std::vector<EyePit> out;
  const float link = 1.5f * s.sample_spacing_mm;
  for (const Region& r : hk_regions(fine, HkClass::kConcaveElliptical, link, s.sample_spacing_mm)) {
    // Spec step 2 takes the maximum-K pit point; the K-weighted centre of the pit region is
    // steadier (4-5 mm median error against 5-9 mm on sfm3448, before the offset).
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    double weight = 0, top_k = 0;
    std::size_t in_reach = 0;
    for (const std::uint32_t m : r.members) {
      const double d = (fine[m].position.cast<double>() - nose).norm();
      if (d < s.eye_reach_min_mm || d > s.eye_reach_max_mm) continue;
      centroid += fine[m].gauss * fine[m].position.cast<double>();
      weight += fine[m].gauss;
      top_k = std::max<double>(top_k, fine[m].gauss);
      ++in_reach;
    }
    if (in_reach == 0 || weight <= 0) continue;
    centroid /= weight;
    // Spec step 3: the point must rest on data; take the supported member nearest the centre.
    const SurfaceSample* pick = nullptr;
    double nearest = 1e300;
    for (const std::uint32_t m : r.members) {
      if (!supported[m]) continue;
      const double d = (fine[m].position.cast<double>() - centroid).squaredNorm();
      if (d < nearest) {
        nearest = d;
        pick = &fine[m];
      }
    }
    if (!pick || nearest > double(s.eye_snap_mm) * s.eye_snap_mm) continue;
    const double area = static_cast<double>(in_reach) * s.sample_spacing_mm * s.sample_spacing_mm;
    out.push_back({pick->position.cast<double>(), top_k, area * weight / double(in_reach)});
  }
  return out;
}

namespace {
double gauss_weight(double deviation, double sigma) {
  return std::exp(-0.5 * (deviation / sigma) * (deviation / sigma));
}
}  // namespace

Triple best_triple(const NoseCandidate& nose, const std::vector<EyePit>& pits,
                   const Eigen::Vector3d& forward, const LandmarkSettings& s) {
  Triple best;
  for (std::size_t i = 0; i < pits.size(); ++i) {
    for (std::size_t j = i + 1; j < pits.size(); ++j) {
      Eigen::Vector3d a = pits[i].position, b = pits[j].position;
      if ((b - a).norm() > s.eye_distance_max_mm + 10.0f) continue;
      // x runs from the subject's right to the left: (x cross up) points out of the face.
      if ((b - a).cross(0.5 * (a + b) - nose.position).dot(forward) < 0) std::swap(a, b);
      // The corners lie off the pit centres by the calibrated offset (canonical frame).
      Eigen::Isometry3d t;
      try {
        t = canonical_transform({nose.position, a, b}, s.frame);
        const Eigen::Matrix3d axes = t.rotation().transpose();
        const Eigen::Vector3d o = s.eye_offset_mm.cast<double>();
        a += axes * Eigen::Vector3d(-o.x(), o.y(), o.z());
        b += axes * o;
        t = canonical_transform({nose.position, a, b}, s.frame);
      } catch (const Error&) {
        continue;
      }
      const double d = (b - a).norm();
      if (d < s.eye_distance_min_mm || d > s.eye_distance_max_mm) continue;
      const double asym = std::abs((a - nose.position).norm() - (b - nose.position).norm());
      if (asym > s.eye_asymmetry_max_mm) continue;
      const Eigen::Vector3d ca = t * a, cb = t * b;
      const double height = 0.5 * (ca.y() + cb.y()), depth = -0.5 * (ca.z() + cb.z());
      if (height < s.eye_height_min_mm || height > s.eye_height_max_mm) continue;
      if (depth < s.eye_depth_min_mm) continue;
      // The frame's z must face the sensor, and its y must be the scan's up within max_tilt.
      const Eigen::Matrix3d axes = t.rotation().transpose();  // columns: x, y, z in the scan
      if (axes.col(2).dot(forward) < 0) continue;
      if (axes.col(1).y() < std::cos(s.max_tilt_deg * 3.14159265358979 / 180.0)) continue;
      // Prefer typical geometry and strong pits.
      // Rank by typical geometry (broad: faces vary) and by how much each pit curves: weak,
      // small pits are noise, the eye-corner pits carry 0.5-2 sr of total curvature.
      const double shape = gauss_weight(d - s.eye_distance_typical_mm, 8.0) *
                           gauss_weight(asym, 3.0) *
                           gauss_weight(height - s.eye_height_typical_mm, 8.0);
      const double score = shape * saturate(pits[i].mass) * saturate(pits[j].mass);
      if (score > best.score) {
        best = {nose.position, a, b, score, score};
      }
    }
  }
  return best;
}

Eigen::Vector3d refine_tip_dense(const Implicit& fine_level, const Scan& clean, const KdTree& data,
                                 const FaceTriangle& t, const LandmarkSettings& s) {
  std::vector<std::uint32_t> near;
  data.radius(t.nose_tip.cast<float>(), s.nose_refine_mm, near);
  std::vector<Eigen::Vector3f> pts;
  pts.reserve(near.size());
  for (const std::uint32_t i : near) pts.push_back(clean.points[i]);
  const std::vector<SurfaceSample> on = sample_surface(fine_level, pts, s.fine_hk, s.projection);
  Eigen::Vector3d tip = t.nose_tip;
  for (int it = 0; it < 2; ++it) {
    const Eigen::Vector3d z =
        canonical_transform({tip, t.right_eye_inner, t.left_eye_inner}, s.frame)
            .rotation()
            .transpose()
            .col(2);
    double top = -1e300;
    for (const SurfaceSample& o : on) {
      if (o.ok && o.position.cast<double>().dot(z) > top) {
        top = o.position.cast<double>().dot(z);
        tip = o.position.cast<double>();
      }
    }
  }
  // Optionally, as for the eye pits, the K-weighted centre of the peak around it: intrinsic, so
  // independent of the frame's tilt. With a 6 mm radius the sfm3448 seed-5 medians drop from
  // 1.3-2.2 to 1.1-1.8 mm (laughs gain most), but when the scanner sees only the top of the
  // nose (pitch -40) the visible half of the peak pulls the centre up by ~2 mm; so it is off.
  if (s.nose_centroid_mm > 0) {
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    double w = 0;
    for (const SurfaceSample& o : on) {
      if (!o.ok || o.hk != HkClass::kConvexElliptical) continue;
      if ((o.position.cast<double>() - tip).norm() > s.nose_centroid_mm) continue;
      c += o.gauss * o.position.cast<double>();
      w += o.gauss;
    }
    if (w > 0) {
      c /= w;
      double best = 1e300;
      for (const SurfaceSample& o : on) {
        if (!o.ok) continue;
        const double d = (o.position.cast<double>() - c).squaredNorm();
        if (d < best) {
          best = d;
          tip = o.position.cast<double>();
        }
      }
    }
  }
  return tip;
}

}  // namespace mpuface::landmarks_detail
