// The kd-tree ICP baseline: its correspondences against brute force, known poses recovered on a
// synthetic enrolled face (point-to-plane and point-to-point), degenerate inputs, and timings.
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

#include "enroll/enroll.hpp"
#include "enrolled_face.hpp"
#include "match/matchers.hpp"
#include "match_test_util.hpp"
#include "registration/kdtree_correspondence.hpp"
#include "synth/capture.hpp"
#include "test_util.hpp"

namespace mpuface {
namespace {

using mpuface::testing::expect_error;
using Clock = std::chrono::steady_clock;

Scan random_cloud(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-50.0f, 50.0f);
  Scan s;
  for (std::size_t i = 0; i < n; ++i) {
    s.points.emplace_back(u(rng), u(rng), u(rng));
    s.normals.push_back(Eigen::Vector3f(u(rng), u(rng), u(rng)).normalized());
  }
  return s;
}

TEST(MatchKdtree, CorrespondenceMatchesBruteForce) {
  for (const std::size_t n : {1u, 10u, 1000u, 20000u}) {
    const Scan cloud = random_cloud(n, static_cast<unsigned>(n) + 7);
    const KdTree tree(cloud.points);
    const KdTreeCorrespondence plane{&tree, &cloud, true, false},
        point{&tree, &cloud, false, false}, probe_plane{&tree, &cloud, true, true};
    std::mt19937 rng(static_cast<unsigned>(n));
    std::uniform_real_distribution<double> u(-60.0, 60.0);
    for (int q = 0; q < 400; ++q) {
      // Every fourth query is a cloud point itself (distance 0).
      const Eigen::Vector3d p = q % 4 == 0 ? cloud.points[rng() % n].cast<double>()
                                           : Eigen::Vector3d(u(rng), u(rng), u(rng));
      std::size_t best = 0;
      double best_d2 = std::numeric_limits<double>::infinity();
      for (std::size_t i = 0; i < n; ++i) {
        const double d2 = (p - cloud.points[i].cast<double>()).squaredNorm();
        if (d2 < best_d2) best_d2 = d2, best = i;
      }
      const Eigen::Vector3d y = cloud.points[best].cast<double>();
      const Eigen::Vector3d ny = cloud.normals[best].cast<double>();
      const Correspondence a = plane(p, Eigen::Vector3d::UnitZ());
      ASSERT_TRUE(a.valid);
      ASSERT_EQ(a.target, y) << "n " << n << " query " << q;
      EXPECT_EQ(a.normal, ny);
      EXPECT_EQ(a.distance, (p - y).dot(ny));
      const Eigen::Vector3d pn = Eigen::Vector3d(1, 2, 2) / 3;  // the probe's normal, if asked
      const Correspondence c = probe_plane(p, pn);
      EXPECT_TRUE(c.target == y && c.normal == pn && c.distance == (p - y).dot(pn));
      EXPECT_EQ(probe_plane(p, Eigen::Vector3d::Zero()).normal, ny);  // none: the gallery's
      const Correspondence b = point(p, Eigen::Vector3d::UnitZ());
      ASSERT_TRUE(b.valid && b.target == y);
      EXPECT_EQ(b.distance, (p - y).norm());
      // (p - y) / |p - y|, so that the plane term is |p - y|; zero where p = y.
      EXPECT_EQ(b.normal,
                b.distance > 0 ? Eigen::Vector3d((p - y) / b.distance) : Eigen::Vector3d::Zero());
    }
  }
  const Scan none;
  const KdTree empty(none.points);
  EXPECT_FALSE(
      (KdTreeCorrespondence{&empty, &none, true, false}(Eigen::Vector3d::Zero(), {})).valid);
}

const EnrollResult& kdtree_face() {
  return testing::enrolled_face(9, 1, "frontal1");
}

using testing::probe_of;

Eigen::Isometry3d motion(double deg, double mm) {
  Eigen::Isometry3d m = Eigen::Isometry3d::Identity();
  m.rotate(Eigen::AngleAxisd(deg * M_PI / 180.0, Eigen::Vector3d(1, 2, 3).normalized()));
  m.pretranslate(mm * Eigen::Vector3d(1, -1, 2).normalized());
  return m;
}

// RMS over the probe points of |pose q - truth q|.
double kdtree_pose_rms(const Scan& probe, const Eigen::Isometry3d& pose,
                       const Eigen::Isometry3d& truth) {
  double sum = 0;
  for (const Eigen::Vector3f& q : probe.points) {
    sum += (pose * q.cast<double>() - truth * q.cast<double>()).squaredNorm();
  }
  return std::sqrt(sum / static_cast<double>(probe.points.size()));
}

// Recovers the motion from the identity, on exact and on noisy (0.1 mm) probe points.
void expect_recovers(bool point_to_plane, double max_rms_mm, const IcpSettings& settings) {
  const EnrollResult& f = kdtree_face();
  const auto matcher = make_kdtree_matcher(point_to_plane);
  matcher->prepare({GalleryItem{&f.tmpl, &f.registered}});
  for (const float noise : {0.0f, 0.1f}) {
    for (const double offset : {2.0, 5.0}) {
      const Eigen::Isometry3d m = motion(offset, offset);
      const Scan probe = probe_of(f.registered, m, noise);
      ASSERT_GT(probe.points.size(), 2500u);
      const MatchResult r = matcher->match(probe, 0, Eigen::Isometry3d::Identity(), settings);
      const double rms = kdtree_pose_rms(probe, r.pose, m.inverse());
      std::printf(
          "%s %.0f deg / %.0f mm, noise %.1f mm: pose RMS %.4f mm, %d iterations, "
          "RMS distance %.3f mm, inliers %.3f\n",
          matcher->name().c_str(), offset, offset, noise, rms, r.iterations, std::sqrt(r.mse_mm2),
          r.inlier_fraction);
      EXPECT_LT(rms, max_rms_mm) << offset << " " << noise;
      // Point-to-point on noisy points still creeps along the surface at max_iterations.
      EXPECT_TRUE(r.converged || (!point_to_plane && noise > 0)) << offset << " " << noise;
      EXPECT_GT(r.inlier_fraction, 0.9) << offset << " " << noise;
      EXPECT_LT(std::sqrt(r.mse_mm2), 0.05 + 2 * noise) << offset << " " << noise;
    }
  }
}

TEST(MatchKdtree, RecoversKnownPosePointToPlane) {
  expect_recovers(true, 0.1, {});
}

TEST(MatchKdtree, RecoversKnownPosePointToPoint) {
  // Point-to-point converges linearly (Besl & McKay): it needs more iterations than the default.
  IcpSettings s;
  s.max_iterations = 150;
  expect_recovers(false, 0.3, s);
}

TEST(MatchKdtree, EmptyGalleryFarAndSinglePointProbes) {
  const EnrollResult& f = kdtree_face();
  const Scan empty;
  const auto matcher = make_kdtree_matcher();
  EXPECT_EQ(matcher->name(), "kdtree");
  EXPECT_EQ(make_kdtree_matcher(false)->name(), "kdtree-point-to-point");
  matcher->prepare({GalleryItem{nullptr, &empty}, GalleryItem{&f.tmpl, &f.registered},
                    GalleryItem{nullptr, nullptr}});
  const Scan probe = probe_of(f.registered, motion(2, 2));
  for (const std::size_t item : {0u, 2u}) {  // nothing to correspond to
    const MatchResult r = matcher->match(probe, item, Eigen::Isometry3d::Identity(), {});
    EXPECT_EQ(r.inliers, 0u);
    EXPECT_EQ(r.inlier_fraction, 0.0);
  }
  Eigen::Isometry3d far = Eigen::Isometry3d::Identity();
  far.translate(Eigen::Vector3d(0, 0, 500));  // every nearest point is ~500 mm away
  const MatchResult r =
      matcher->match(probe_of(f.registered, far), 1, Eigen::Isometry3d::Identity(), {});
  EXPECT_EQ(r.inliers, 0u);
  EXPECT_TRUE(r.pose.matrix().allFinite());
  Scan one;
  one.points = {probe.points[100]};
  one.normals = {probe.normals[100]};
  const MatchResult s = matcher->match(one, 1, Eigen::Isometry3d::Identity(), {});
  EXPECT_LE(s.inliers, 1u);
  EXPECT_TRUE(s.pose.matrix().allFinite());
  Scan bare = one;
  bare.normals.clear();  // a probe without normals is fine for these correspondences
  EXPECT_TRUE(matcher->match(bare, 1, Eigen::Isometry3d::Identity(), {}).pose.matrix().allFinite());
}

TEST(MatchKdtree, RejectsBadArguments) {
  const auto matcher = make_kdtree_matcher();
  matcher->prepare({});
  expect_error([&] { matcher->match(Scan{}, 0, Eigen::Isometry3d::Identity(), {}); },
               ErrorKind::kUsage, "gallery item 0 out of range (0 prepared)");
  Scan bare = random_cloud(10, 1);
  bare.normals.clear();
  const auto prepare_bare = [&] { matcher->prepare({GalleryItem{nullptr, &bare}}); };
  expect_error(prepare_bare, ErrorKind::kUsage, "has 0 normals for 10 points");
  make_kdtree_matcher(false)->prepare({GalleryItem{nullptr, &bare}});  // point-to-point: fine
}

// The numbers the issue asks for (ms per match, iterations, ns per NN query; not bounds), and
// results that do not depend on the thread count (the correspondences are thread-safe).
TEST(MatchKdtree, Timings) {
  const EnrollResult& f = kdtree_face();
  const Scan probe = probe_of(f.registered, motion(5, 5));
  const auto ms_since = [](Clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  };
  const int threads = omp_get_max_threads();
  for (const bool plane : {true, false}) {
    const auto matcher = make_kdtree_matcher(plane);
    matcher->prepare({GalleryItem{&f.tmpl, &f.registered}});
    MatchResult one;
    for (const int t : {1, 2}) {
      omp_set_num_threads(t);
      MatchResult r;
      double best = std::numeric_limits<double>::infinity();
      for (int rep = 0; rep < 5; ++rep) {
        const auto t0 = Clock::now();
        r = matcher->match(probe, 0, Eigen::Isometry3d::Identity(), {});
        best = std::min(best, ms_since(t0));
      }
      std::printf("%s, %zu probe points, %d thread(s): %.2f ms per match, %d iterations\n",
                  matcher->name().c_str(), probe.points.size(), t, best, r.iterations);
      if (t == 1) one = r;
      EXPECT_EQ(r.pose.matrix(), one.pose.matrix());
      EXPECT_EQ(r.inliers, one.inliers);
    }
  }
  omp_set_num_threads(threads);
  // Single-threaded queries from the start pose (5 deg / 5 mm off) and from the aligned pose.
  const KdTree tree(f.registered.points);
  const KdTreeCorrespondence step{&tree, &f.registered, true, false};
  const Scan aligned = probe_of(f.registered, Eigen::Isometry3d::Identity(), 0.1f);
  for (const Scan* q : {&probe, &aligned}) {
    std::int64_t sum = 0;
    double check = 0;
    const int reps = 100;
    const double per_query = 1e6 / reps / static_cast<double>(q->points.size());
    auto t0 = Clock::now();
    for (int rep = 0; rep < reps; ++rep) {
      for (const Eigen::Vector3f& p : q->points) sum += tree.nearest(p);
    }
    const double nn_ns = ms_since(t0) * per_query;
    t0 = Clock::now();
    for (int rep = 0; rep < reps; ++rep) {
      for (const Eigen::Vector3f& p : q->points) check += step(p.cast<double>(), {}).distance;
    }
    std::printf("%s, gallery %zu points: %.0f ns per nearest(), %.0f ns per correspondence\n",
                q == &probe ? "start" : "aligned", f.registered.points.size(), nn_ns,
                ms_since(t0) * per_query);
    EXPECT_GT(sum, 0);
    EXPECT_TRUE(std::isfinite(check));
  }
}

}  // namespace
}  // namespace mpuface
