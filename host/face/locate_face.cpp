// The landmark-free face search (locate_face.hpp): the mean face registered to the scan around
// each nose candidate from a grid of start rotations, by the shared ICP loop with kd-tree
// correspondences (Besl & McKay 1992; point-to-plane, Chen & Medioni 1992). The mean face is
// the moving point set, so that hair, neck, shoulders and background in the scan, which the
// mean face does not have, never pull it: only the scan's surface under the mean face counts.
#include <algorithm>
#include <cmath>

#include "core/format.hpp"
#include "face/frame_refine.hpp"
#include "face/locate_face.hpp"
#include "geometry/kdtree.hpp"
#include "geometry/preprocess.hpp"
#include "registration/kdtree_correspondence.hpp"

namespace mpuface {

namespace {

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

// The mean face's canonical frame placed at `tip`, turned by yaw (towards +x) and pitch
// (looking up lifts the nose: a rotation about +x by -pitch).
Eigen::Isometry3d start_pose(const Eigen::Vector3f& tip, double yaw_deg, double pitch_deg) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = (Eigen::AngleAxisd(yaw_deg * kDegToRad, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(-pitch_deg * kDegToRad, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  t.translation() = tip.cast<double>();
  return t;
}

struct Trial {
  MatchResult r;
  int candidate = -1;
  bool plausible = false;
  bool preferred = true;  // its candidate lies near the top of its surface (a head's nose)
};

// Upright (the face's +y within max_tilt of the scan's +y) and facing the viewer.
bool plausible(const Eigen::Isometry3d& pose, float max_tilt_deg) {
  const Eigen::Vector3d up = pose.linear().col(1), out = pose.linear().col(2);
  return up.y() >= std::cos(max_tilt_deg * kDegToRad) && out.z() > 0.1;
}

bool better(const Trial& a, const Trial& b) {
  if (a.plausible != b.plausible) return a.plausible;
  if (a.preferred != b.preferred) return a.preferred;
  if (a.r.inlier_fraction != b.r.inlier_fraction) return a.r.inlier_fraction > b.r.inlier_fraction;
  return a.r.mse_mm2 < b.r.mse_mm2;
}

// The scan as the mean face is registered to: resampled to the search grid, in a kd-tree.
struct Target {
  Scan scan;
  KdTree tree;
  Target(const Scan& in, const ScanQuality& q, const LocateFaceSettings& s)
      : scan(grid(in, std::max(s.search_grid_mm, static_cast<float>(q.spacing_mm)))),
        tree(scan.points) {}
  static Scan grid(const Scan& in, float spacing) {
    Scan points;
    points.points = in.points;
    return resample_uniform(points, spacing);
  }
};

// How far the located tip stands out of the ring 25-40 mm around it in the face's own x/y (the
// median depth of the ring; points 80 mm behind are background): a nose stands >= ~12 mm out of
// cheeks, brow and lip, a plane not at all, a face-sized ball (r = 75 mm) ~7 mm.
double located_protrusion(const Scan& scan, const Eigen::Isometry3d& to_canonical) {
  double tip = -1e300;
  std::vector<double> ring;
  for (const Eigen::Vector3f& p : scan.points) {
    const Eigen::Vector3d c = to_canonical * p.cast<double>();
    const double r = c.head<2>().norm();
    if (r <= 8.0) tip = std::max(tip, c.z());
    if (r >= 25.0 && r <= 40.0 && c.z() > -80.0) ring.push_back(c.z());
  }
  if (ring.size() < 10 || tip < -1e299) return 0;
  const auto mid = ring.begin() + static_cast<std::ptrdiff_t>(ring.size() / 2);
  std::nth_element(ring.begin(), mid, ring.end());
  return tip - *mid;
}

// The final tolerance must admit the sensor's noise and depth steps.
IcpSettings tolerances_for(const LocateFaceSettings& s, const ScanQuality& q) {
  IcpSettings icp = s.icp;
  icp.tolerance_end_mm = std::max(icp.tolerance_end_mm, 2.0 * q.noise_mm + 0.5 * q.depth_step_mm);
  return icp;
}

// A registration refined on the fine points: how far its tip stands out, and whether it is
// face-like (enough of the mean face on the scan, a nose at its tip).
struct Finalist {
  Trial t;
  double protrusion = 0;
  bool face_like = false;
};

// The other face-like finalists whose nose stands out more than the chosen one's, the most
// protruding first, each far enough from the chosen tip and from those taken before it.
std::vector<Eigen::Isometry3d> alternatives(const std::vector<Finalist>& finalists,
                                            const Finalist& chosen, const LocateFaceSettings& s) {
  std::vector<const Finalist*> order;
  for (const Finalist& f : finalists) {
    if (&f != &chosen && f.face_like && f.protrusion > chosen.protrusion) order.push_back(&f);
  }
  std::stable_sort(order.begin(), order.end(), [](const Finalist* a, const Finalist* b) {
    return a->protrusion > b->protrusion;
  });
  std::vector<Eigen::Vector3d> taken{chosen.t.r.pose.translation()};
  std::vector<Eigen::Isometry3d> out;
  for (const Finalist* f : order) {
    if (static_cast<int>(out.size()) >= s.max_alternatives) break;
    const Eigen::Vector3d tip = f->t.r.pose.translation();
    if (std::any_of(taken.begin(), taken.end(), [&](const Eigen::Vector3d& t) {
          return (t - tip).norm() < s.alternative_min_distance_mm;
        })) {
      continue;
    }
    taken.push_back(tip);
    out.push_back(f->t.r.pose.inverse());
  }
  return out;
}

}  // namespace

MeanFaceFit fit_mean_face(const Scan& scan, const ScanQuality& quality,
                          const Eigen::Isometry3d& to_canonical, const LocateFaceSettings& s) {
  const Target target(scan, quality, s);
  const KdTreeCorrespondence step{&target.tree, &target.scan, true, true};
  const Scan fine =
      subsample_stride(reference_upper_face(), static_cast<std::size_t>(s.final_points));
  // Tighter than the search's tolerance: the fits of nearby frames must differ.
  IcpSettings icp = s.icp;
  icp.tolerance_end_mm = std::max(2.0, 2.0 * quality.noise_mm + 0.5 * quality.depth_step_mm);
  icp.tolerance_start_mm = 3.0 * icp.tolerance_end_mm;
  icp.max_iterations = s.search_iterations;
  icp.schedule_iterations = s.search_iterations;
  const MatchResult r = run_icp(fine.points, fine.normals, step, to_canonical.inverse(), icp);
  MeanFaceFit out;
  out.inlier_fraction = r.inlier_fraction;
  out.rms_mm = std::sqrt(r.mse_mm2);
  return out;
}

FaceLocation locate_face(const Scan& scan, const ScanQuality& quality,
                         const LocateFaceSettings& s) {
  FaceLocation out;
  const std::vector<NoseCandidatePoint> candidates = nose_tip_candidates(scan, quality, s.nose);
  out.candidates = static_cast<int>(candidates.size());
  if (candidates.empty()) {
    out.reason = "nothing stands out like a nose tip";
    return out;
  }
  const Target target(scan, quality, s);
  const KdTreeCorrespondence step{&target.tree, &target.scan, true, true};
  const Scan& ref = reference_upper_face();
  const Scan search = subsample_stride(ref, static_cast<std::size_t>(s.search_points));
  const Scan fine = subsample_stride(ref, static_cast<std::size_t>(s.final_points));
  const IcpSettings icp = tolerances_for(s, quality);
  IcpSettings quick = icp;
  quick.max_iterations = s.search_iterations;
  quick.schedule_iterations = s.search_iterations;

  // The (candidate, start) pairs: every start for a candidate along the view direction, the
  // starts near its own direction for a pitched one.
  struct Start {
    std::size_t candidate, yaw, pitch;
  };
  std::vector<Start> starts;
  std::size_t n_candidates = 0;
  int frontal = 0;
  for (std::size_t c = 0; c < candidates.size(); ++c) {
    const bool pitched = candidates[c].view_pitch_deg != 0.0f;
    if (!pitched && frontal++ >= std::max(1, s.max_candidates)) continue;
    ++n_candidates;
    for (std::size_t yaw = 0; yaw < s.start_yaw_deg.size(); ++yaw) {
      for (std::size_t pitch = 0; pitch < s.start_pitch_deg.size(); ++pitch) {
        if (pitched && std::abs(s.start_pitch_deg[pitch] - candidates[c].view_pitch_deg) >
                           s.pitched_start_window_deg) {
          continue;
        }
        starts.push_back({c, yaw, pitch});
      }
    }
  }
  // Every start is independent: the trials run in parallel, each ICP on one thread (OpenMP
  // does not nest by default), and the order of `trials` is fixed.
  std::vector<Trial> trials(starts.size());
  const long n_trials = static_cast<long>(trials.size());
#pragma omp parallel for schedule(dynamic)
  for (long i = 0; i < n_trials; ++i) {
    const Start& st = starts[static_cast<std::size_t>(i)];
    Trial& t = trials[static_cast<std::size_t>(i)];
    t.candidate = static_cast<int>(st.candidate);
    t.preferred = !candidates[st.candidate].far_below_top;
    t.r = run_icp(search.points, search.normals, step,
                  start_pose(candidates[st.candidate].position, s.start_yaw_deg[st.yaw],
                             s.start_pitch_deg[st.pitch]),
                  quick);
    t.plausible = plausible(t.r.pose, s.max_tilt_deg);
  }
  std::stable_sort(trials.begin(), trials.end(), better);
  // The finalists: the best start of each of the best candidates, so that one wrong place that
  // many starts reach (a smooth forehead, a shoulder) cannot take every place. Each is refined
  // and must then be face-like, a nose at its tip included: the mean face registered onto a
  // face whose nose it missed can cover as much of the surface as the right registration.
  IcpSettings final_icp = icp;
  final_icp.tolerance_start_mm = std::min(icp.tolerance_start_mm, 3.0 * icp.tolerance_end_mm);
  const double min_protrusion = std::max(0.5 * s.min_nose_protrusion_mm,
                                         s.min_nose_protrusion_mm - 0.5 * quality.depth_step_mm);
  std::vector<Finalist> finalists;
  for (const Trial& quick_trial : trials) {
    if (static_cast<int>(finalists.size()) >= s.finalists || !quick_trial.plausible) break;
    if (std::any_of(finalists.begin(), finalists.end(),
                    [&](const Finalist& f) { return f.t.candidate == quick_trial.candidate; })) {
      continue;
    }
    // Refined, or as the search left it where that fits the fine points better: trimmed ICP
    // lowers the residual of its inliers, not always their share (an unusual face slides off
    // the mean face, measured 0.83 of it at the search's pose, 0.69 refined).
    Finalist f{quick_trial};
    IcpSettings evaluate_only = final_icp;
    evaluate_only.max_iterations = 0;
    const MatchResult as_found =
        run_icp(fine.points, fine.normals, step, quick_trial.r.pose, evaluate_only);
    f.t.r = run_icp(fine.points, fine.normals, step, quick_trial.r.pose, final_icp);
    if (as_found.inlier_fraction > f.t.r.inlier_fraction) f.t.r = as_found;
    f.t.plausible = plausible(f.t.r.pose, s.max_tilt_deg);
    f.protrusion = f.t.plausible ? located_protrusion(scan, f.t.r.pose.inverse()) : 0.0;
    f.face_like = f.t.plausible && f.t.r.inlier_fraction >= s.min_inlier_fraction &&
                  f.protrusion >= min_protrusion;
    finalists.push_back(std::move(f));
  }
  // The winner: the first face-like finalist in the search's order (which puts candidates near
  // the top of their surface first), else the first. The refined fits of different places do
  // not compare: a shoulder under the mean face can cover as much of it as the face (0.84
  // against 0.83 measured on a depth camera's capture), the mean face slid down an unusual
  // face onto its upper lip more than on its nose (0.84 against 0.81).
  const Finalist* pick = finalists.empty() ? nullptr : &finalists.front();
  for (const Finalist& f : finalists) {
    if (f.face_like) {
      pick = &f;
      break;
    }
  }
  const Finalist chosen = pick ? *pick : Finalist{};  // none: candidate -1, not plausible
  if (pick) out.alternatives = alternatives(finalists, *pick, s);
  const Trial& best = chosen.t;
  const std::string what = std::to_string(n_candidates) + " nose candidates, " +
                           std::to_string(trials.size()) +
                           " starts; best: " + fixed(best.r.inlier_fraction, 2) +
                           " of the mean face within " + fixed(final_icp.tolerance_end_mm, 1) +
                           " mm, RMS " + fixed(std::sqrt(best.r.mse_mm2), 2) + " mm";
  if (best.candidate < 0 || !best.plausible) {
    out.reason = "no registration of the mean face is upright and facing the sensor (" +
                 std::to_string(trials.size()) + " starts)";
    return out;
  }
  out.inlier_fraction = best.r.inlier_fraction;
  out.rms_mm = std::sqrt(best.r.mse_mm2);
  if (best.r.inlier_fraction < s.min_inlier_fraction) {
    out.reason =
        "no face-like surface: " + what + " (need " + fixed(s.min_inlier_fraction, 2) + ")";
    return out;
  }
  if (!chosen.face_like) {
    out.reason =
        "no face-like surface: the located nose tip stands " + fixed(chosen.protrusion, 1) +
        " mm out of the surface 25-40 mm around it (a nose: >= " + fixed(min_protrusion, 1) +
        " mm); " + what;
    return out;
  }
  out.found = true;
  out.to_canonical = best.r.pose.inverse();
  out.confidence = std::clamp(
      (best.r.inlier_fraction - s.min_inlier_fraction) / (1.0 - s.min_inlier_fraction), 0.0, 1.0);
  out.reason = "face located: " + what;
  return out;
}

Scan cut_face_region(const Scan& scan, const FaceLocation& location, const LocateFaceSettings& s) {
  Scan out = scan;
  std::vector<char> keep(scan.points.size());
  const double r2 = double(s.region_radius_mm) * s.region_radius_mm;
  for (std::size_t i = 0; i < keep.size(); ++i) {
    const Eigen::Vector3d c = location.to_canonical * scan.points[i].cast<double>();
    keep[i] = (std::abs(c.x()) <= s.region_half_width_mm && c.y() <= s.region_above_mm &&
               c.y() >= -s.region_below_mm && c.z() >= -s.region_behind_mm) ||
              c.squaredNorm() <= r2;
  }
  keep_points(out, keep);
  return out;
}

}  // namespace mpuface
