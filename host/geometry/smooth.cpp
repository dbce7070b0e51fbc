// Denoising by projection onto local planes: each point moves onto the least-squares plane of
// its k nearest neighbours (one step of the moving-least-squares projection of Alexa et al.,
// "Point set surfaces", IEEE Visualization 2001, with a Gaussian weight of the distance). It
// averages a depth camera's noise and depth steps along the surface normal while leaving the
// points' spread along the surface as it was.
#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/Eigenvalues>

#include "geometry/kdtree.hpp"
#include "geometry/preprocess.hpp"
#include "mpuface/error.hpp"

namespace mpuface {

void smooth_to_local_planes(Scan& scan, const SmoothSettings& s) {
  if (s.k < 3 || s.passes < 0) {
    throw Error(ErrorKind::kUsage, "smoothing needs k >= 3 and passes >= 0");
  }
  if (scan.points.size() < static_cast<std::size_t>(s.k)) return;
  for (int pass = 0; pass < s.passes; ++pass) {
    const std::vector<Eigen::Vector3f> before = scan.points;
    const KdTree tree(before);
    const long n = static_cast<long>(before.size());
#pragma omp parallel
    {
      std::vector<std::uint32_t> idx;
      std::vector<float> d2;
#pragma omp for schedule(static)
      for (long i = 0; i < n; ++i) {
        const Eigen::Vector3f& p = before[static_cast<std::size_t>(i)];
        tree.knn(p, s.k, idx, d2);
        // Gaussian weights with the neighbourhood's own scale (its farthest neighbour).
        const double h2 = std::max(1e-6, static_cast<double>(d2.back()));
        Eigen::Vector3d mean = Eigen::Vector3d::Zero();
        double wsum = 0;
        for (std::size_t j = 0; j < idx.size(); ++j) {
          const double w = std::exp(-d2[j] / h2);
          mean += w * before[idx[j]].cast<double>();
          wsum += w;
        }
        mean /= wsum;
        Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
        for (std::size_t j = 0; j < idx.size(); ++j) {
          const double w = std::exp(-d2[j] / h2);
          const Eigen::Vector3d c = before[idx[j]].cast<double>() - mean;
          cov += w * c * c.transpose();
        }
        const Eigen::Vector3d normal =
            Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(cov).eigenvectors().col(0);
        const Eigen::Vector3d q = p.cast<double>();
        scan.points[static_cast<std::size_t>(i)] =
            (q - (q - mean).dot(normal) * normal).cast<float>();
      }
    }
  }
}

}  // namespace mpuface
