#include "face/scan_quality.hpp"

#include "face/face_settings.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/Eigenvalues>

#include "geometry/kdtree.hpp"

namespace mpuface {

namespace {

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

// Distinct depths 0.05 mm apart or more; when most points share a depth with others (a sensor
// that keeps depth in steps), the median gap between neighbouring distinct depths.
double depth_step(const Scan& scan) {
  std::vector<double> z;
  z.reserve(scan.points.size());
  for (const Eigen::Vector3f& p : scan.points) z.push_back(std::round(p.z() * 1000.0) / 1000.0);
  std::sort(z.begin(), z.end());
  z.erase(std::unique(z.begin(), z.end()), z.end());
  if (z.size() < 3 || z.size() * 4 > scan.points.size()) return 0;  // continuous depth
  std::vector<double> gaps;
  for (std::size_t i = 1; i < z.size(); ++i) {
    if (z[i] - z[i - 1] >= 0.05) gaps.push_back(z[i] - z[i - 1]);
  }
  // Steps under half a millimetre change no threshold, and noise on continuous depth leaves
  // small gaps that are no steps (rounding to the micrometre merges close depths).
  const double step = median(gaps);
  return step >= 0.5 ? step : 0.0;
}

}  // namespace

ScanQuality measure_scan(const Scan& scan) {
  ScanQuality q;
  q.points = scan.points.size();
  if (scan.points.size() < 13) return q;
  const KdTree tree(scan.points);
  const std::size_t stride = std::max<std::size_t>(1, scan.points.size() / 2000);
  std::vector<std::uint32_t> idx;
  std::vector<float> d2;
  std::vector<double> nearest, residual2;
  for (std::size_t i = 0; i < scan.points.size(); i += stride) {
    tree.knn(scan.points[i], 12, idx, d2);
    if (idx.size() < 12) continue;
    nearest.push_back(std::sqrt(static_cast<double>(d2[1])));
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const std::uint32_t j : idx) mean += scan.points[j].cast<double>();
    mean /= static_cast<double>(idx.size());
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (const std::uint32_t j : idx) {
      const Eigen::Vector3d c = scan.points[j].cast<double>() - mean;
      cov += c * c.transpose();
    }
    // The smallest eigenvalue of the scatter matrix is the sum of squared plane distances.
    const double smallest = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(cov).eigenvalues()(0);
    residual2.push_back(std::max(0.0, smallest) / static_cast<double>(idx.size()));
  }
  q.spacing_mm = median(nearest);
  double sum = 0;
  for (const double r : residual2) sum += r;
  q.noise_mm = residual2.empty() ? 0 : std::sqrt(sum / static_cast<double>(residual2.size()));
  q.depth_step_mm = depth_step(scan);
  return q;
}

FaceSettings adapt_face_settings(const FaceSettings& in, const ScanQuality& q) {
  // Settings already adapted (or told not to adapt) stay: adapting is not repeated, so that the
  // limits lowered by a depth step are lowered once.
  if (!in.adapt_to_scan) return in;
  FaceSettings s = in;
  s.adapt_to_scan = false;
  const float spacing = static_cast<float>(q.spacing_mm);
  const float noise = static_cast<float>(q.noise_mm);
  const float step = static_cast<float>(q.depth_step_mm);
  // Normals: a PCA over a neighbourhood wide enough to average the noise and the depth steps
  // (Mitra & Nguyen 2003: the error of PCA normals grows with noise / neighbourhood radius).
  if (noise > 0.4f) s.normals.k = std::max(s.normals.k, std::min(40, int(std::lround(40 * noise))));
  // Depth steps count as noise even where a point's nearest neighbours share its step (the
  // local-plane residual then underrates them): uniform quantisation of step q has RMS q/sqrt(12).
  if (noise > s.smooth_above_noise_mm || step / std::sqrt(12.0f) > s.smooth_above_noise_mm) {
    s.smooth = true;
    s.smoothing.k = std::max(s.smoothing.k, s.normals.k);
  }
  // A spike stands out of its neighbours' plane by clearly more than the noise and a step.
  s.spikes.max_offset_mm = std::max(s.spikes.max_offset_mm, 3.0f * noise + step);
  // MPU: a local fit is accepted when its error is below epsilon (Ohtake et al. 2003, Sect. 3);
  // below the noise the octree would follow the noise down to the deepest level.
  s.mpu.epsilon_mm = std::max(s.mpu.epsilon_mm, 0.7 * noise);
  // Samples and "is this on data" checks follow the point spacing.
  s.landmarks.sample_spacing_mm = std::max(s.landmarks.sample_spacing_mm, spacing);
  s.landmarks.hole_distance_mm = std::max(s.landmarks.hole_distance_mm, 1.5f * spacing + step);
  s.landmarks.eye_snap_mm = std::max(s.landmarks.eye_snap_mm, 2.0f * spacing);
  // Mirror distances include the noise of both sides, protrusion is read in depth steps.
  s.landmarks.fallback_max_asymmetry_mm =
      std::max(s.landmarks.fallback_max_asymmetry_mm, 1.5f + 2.0f * noise + 0.25f * step);
  s.landmarks.fallback_min_protrusion_mm =
      std::min(s.landmarks.fallback_min_protrusion_mm,
               std::max(6.0f, s.landmarks.fallback_min_protrusion_mm - step));
  s.frame_tolerance_mm = std::max(s.frame_tolerance_mm, 2.0 * q.noise_mm + 0.5 * q.depth_step_mm);
  return s;
}

}  // namespace mpuface
