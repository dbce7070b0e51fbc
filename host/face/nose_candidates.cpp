// Nose-tip candidates by protrusion along the view direction: the nose tip is the point of a
// frontal or near-frontal face nearest the sensor, and it stands clear of the cheeks, the brow
// and the upper lip around it (Colombo, Cusano & Schettini 2006; Mian, Bennamoun & Owens 2007
// take the nose as the most protruding point of horizontal slices). The ring test rejects the
// head's silhouette, where half the ring is background far behind.
#include <algorithm>
#include <cmath>
#include <optional>
#include <unordered_map>
#include <vector>

#include "face/locate_face.hpp"
#include "geometry/preprocess.hpp"

namespace mpuface {

namespace {

// Points binned on an x/y grid for ring queries.
class XyGrid {
 public:
  XyGrid(const std::vector<Eigen::Vector3f>& points, float cell) : points_(points), cell_(cell) {
    for (std::uint32_t i = 0; i < points.size(); ++i)
      bins_[key(cell_of(points[i].x()), cell_of(points[i].y()))].push_back(i);
  }
  template <class F>
  void for_each_within(const Eigen::Vector3f& c, float r, F&& f) const {
    any_within(c, r, [&](std::uint32_t i) {
      f(i);
      return false;
    });
  }
  // Whether pred(i) holds for a point i of the cells within r of c; stops at the first.
  template <class F>
  bool any_within(const Eigen::Vector3f& c, float r, F&& pred) const {
    const int x0 = cell_of(c.x() - r), x1 = cell_of(c.x() + r);
    const int y0 = cell_of(c.y() - r), y1 = cell_of(c.y() + r);
    for (int x = x0; x <= x1; ++x) {
      for (int y = y0; y <= y1; ++y) {
        const auto it = bins_.find(key(x, y));
        if (it == bins_.end()) continue;
        for (const std::uint32_t i : it->second) {
          if (pred(i)) return true;
        }
      }
    }
    return false;
  }

 private:
  int cell_of(float v) const { return static_cast<int>(std::floor(v / cell_)); }
  static long long key(int x, int y) {
    return (static_cast<long long>(x) << 32) ^ (y & 0xffffffffLL);
  }
  const std::vector<Eigen::Vector3f>& points_;
  float cell_;
  std::unordered_map<long long, std::vector<std::uint32_t>> bins_;
};

float median_of(std::vector<float>& v) {
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

// Point i of `p` as a candidate: the highest point (+z) within local_max_mm across, standing
// out of its ring in enough sectors; nullopt otherwise. `sector`: the caller's scratch.
std::optional<NoseCandidatePoint> candidate_at(const std::vector<Eigen::Vector3f>& p,
                                               std::uint32_t i, const XyGrid& grid, float step,
                                               const NoseSearchSettings& s,
                                               std::vector<std::vector<float>>& sector) {
  const Eigen::Vector3f& c = p[i];
  const bool higher = grid.any_within(c, s.local_max_mm, [&](std::uint32_t j) {
    const Eigen::Vector2f d = (p[j] - c).head<2>();
    // Ties (depth steps) go to the lower index so that a flat top yields one candidate.
    return d.squaredNorm() <= s.local_max_mm * s.local_max_mm &&
           (p[j].z() > c.z() || (p[j].z() == c.z() && j < i));
  });
  if (higher) return std::nullopt;
  for (auto& v : sector) v.clear();
  const float r0 = s.ring_inner_mm * s.ring_inner_mm, r1 = s.ring_outer_mm * s.ring_outer_mm;
  grid.for_each_within(c, s.ring_outer_mm, [&](std::uint32_t j) {
    const Eigen::Vector2f d = (p[j] - c).head<2>();
    const float d2 = d.squaredNorm();
    const float below = c.z() - p[j].z();
    if (d2 < r0 || d2 > r1 || below > s.background_mm) return;
    const float a = std::atan2(d.y(), d.x());
    const int k = std::clamp(static_cast<int>((a + 3.14159265f) / (6.2831853f / 8)), 0, 7);
    sector[static_cast<std::size_t>(k)].push_back(below);
  });
  std::vector<float> medians;
  for (auto& v : sector) {
    if (!v.empty()) medians.push_back(median_of(v));
  }
  if (static_cast<int>(medians.size()) < s.min_sectors) return std::nullopt;
  const float protrusion = median_of(medians);
  if (protrusion + 0.5f * step < s.min_protrusion_mm) return std::nullopt;
  return NoseCandidatePoint{c, protrusion};
}

// The candidates seen along one view direction: `p` is the coarse scan turned so that the
// direction is +z, `position`s come back in that turned frame.
std::vector<NoseCandidatePoint> candidates_along(const std::vector<Eigen::Vector3f>& p, float step,
                                                 const NoseSearchSettings& s) {
  const XyGrid grid(p, 5.0f);
  // Each point's test in parallel, the candidates then in the points' order (what the stable
  // sort below keeps among equal protrusions).
  std::vector<std::optional<NoseCandidatePoint>> found(p.size());
  const auto count = static_cast<std::int64_t>(p.size());
#pragma omp parallel
  {
    std::vector<std::vector<float>> sector(8);
#pragma omp for schedule(dynamic, 64)
    for (std::int64_t at = 0; at < count; ++at) {
      const auto i = static_cast<std::uint32_t>(at);
      found[i] = candidate_at(p, i, grid, step, s, sector);
    }
  }
  std::vector<NoseCandidatePoint> all;
  for (const std::optional<NoseCandidatePoint>& c : found) {
    if (c) all.push_back(*c);
  }
  std::stable_sort(all.begin(), all.end(),
                   [](const auto& a, const auto& b) { return a.protrusion_mm > b.protrusion_mm; });
  return all;
}

Eigen::Matrix3f pitched_view(float pitch_deg) {
  // Turns the scan so that the direction a face pitched by `pitch_deg` looks along becomes +z
  // (a face looking down, pitch < 0, looks along (0, sin(pitch), cos(pitch))).
  return Eigen::AngleAxisf(pitch_deg * 3.14159265f / 180.0f, Eigen::Vector3f::UnitX())
      .toRotationMatrix();
}

}  // namespace

std::vector<NoseCandidatePoint> nose_tip_candidates(const Scan& scan, const ScanQuality& quality,
                                                    const NoseSearchSettings& s) {
  std::vector<NoseCandidatePoint> out;
  if (scan.points.empty()) return out;
  const float voxel = std::max(s.voxel_mm, static_cast<float>(quality.spacing_mm));
  Scan grid_scan;
  grid_scan.points = scan.points;
  const Scan coarse = resample_uniform(grid_scan, voxel);
  const std::vector<Eigen::Vector3f>& p = coarse.points;
  const float step = static_cast<float>(quality.depth_step_mm);
  // A depth camera's subject is nearer than the room behind it: peaks far behind the nearest
  // point of the capture (chairs, doors, a wall's fixtures) are no nose. The front is the 99.5th
  // percentile of depth, so that a few spikes do not set it.
  std::vector<float> zs;
  zs.reserve(p.size());
  for (const Eigen::Vector3f& q : p) zs.push_back(q.z());
  const auto front_it = zs.begin() + static_cast<std::ptrdiff_t>(0.995 * (zs.size() - 1));
  std::nth_element(zs.begin(), front_it, zs.end());
  const float front = *front_it;
  // A nose lies near the top of its head, a shoulder or a chest far below it: how far the
  // highest point of the surface above a candidate (within head_window_mm across and
  // head_depth_mm in depth) is above it (scans are upright, +y up).
  const auto below_top = [&](const Eigen::Vector3f& c) {
    float top = c.y();
    for (const Eigen::Vector3f& q : p) {
      if (std::abs(q.x() - c.x()) <= s.head_window_mm && q.z() >= c.z() - s.head_depth_mm &&
          q.z() <= c.z() + s.head_depth_mm) {
        top = std::max(top, q.y());
      }
    }
    return top - c.y();
  };
  const auto in_front = [&](const NoseCandidatePoint& c) {
    return c.position.z() >= front - s.max_behind_front_mm;
  };
  // Non-maximum suppression; a kept candidate is marked where it lies far below the top.
  const auto add = [&](NoseCandidatePoint c) {
    for (const NoseCandidatePoint& o : out) {
      if ((o.position - c.position).norm() < s.suppression_mm) return false;
    }
    c.far_below_top = below_top(c.position) > s.max_below_top_mm;
    out.push_back(c);
    return true;
  };

  // Along the view direction: the most protruding peaks ...
  for (const NoseCandidatePoint& c : candidates_along(p, step, s)) {
    if (static_cast<int>(out.size()) >= s.max_candidates) break;
    if (in_front(c)) add(c);
  }
  // ... and the point nearest the viewer that is no lone spike (>= 5 neighbours within 10 mm),
  // which joins the candidates even where its ring test failed (a nose in a hole-ridden capture).
  const XyGrid grid(p, 5.0f);
  int best = -1;
  for (std::uint32_t i = 0; i < p.size(); ++i) {
    if (best >= 0 && p[i].z() <= p[static_cast<std::size_t>(best)].z()) continue;
    int near = 0;
    grid.for_each_within(p[i], 10.0f, [&](std::uint32_t j) {
      near += j != i && (p[j] - p[i]).squaredNorm() <= 100.0f;
    });
    if (near >= 5) best = static_cast<int>(i);
  }
  if (best >= 0) add({p[static_cast<std::size_t>(best)], 0.0f});

  // Along pitched directions: a whole head looking down shows its nose ridge, not its tip,
  // nearest the sensor, so that the tip is no peak along the view direction; along the face's
  // own direction it is again. The peaks found there that no earlier candidate covers join.
  for (const float pitch : s.view_pitch_deg) {
    if (pitch == 0.0f) continue;
    const Eigen::Matrix3f turn = pitched_view(pitch);
    std::vector<Eigen::Vector3f> turned(p.size());
    for (std::size_t i = 0; i < p.size(); ++i) turned[i] = turn * p[i];
    int added = 0;
    for (NoseCandidatePoint c : candidates_along(turned, step, s)) {
      if (added >= s.max_pitched_candidates) break;
      c.position = turn.transpose() * c.position;
      c.view_pitch_deg = pitch;
      if (in_front(c) && add(c)) ++added;
    }
  }
  return out;
}

}  // namespace mpuface
