// The Embree baselines "embree-closest" and "embree-ray" through the Matcher interface, on a
// synthetic enrolled face: known rigid offsets of the template's own registered scan are undone,
// a probe far off the mesh finds nothing, results do not depend on the thread count, and the
// errors name the item. The queries themselves are checked in match_embree_oracle_test.cpp.
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include <gtest/gtest.h>

#include "enroll/enroll.hpp"
#include "enrolled_face.hpp"
#include "match/matchers.hpp"
#include "match_test_util.hpp"
#include "synth/capture.hpp"
#include "test_util.hpp"

namespace mpuface {

// The built-in face (subject 1, frontal1) enrolled once, shared with match_embree_oracle_test.cpp.
namespace {

using mpuface::testing::expect_error;

const EnrollResult& face() {
  return testing::enrolled_face(9, 1, "frontal1");
}

// Both matchers, prepared once on the face (item 0).
const Matcher& matcher(bool ray) {
  static const auto make = [](bool r) {
    std::unique_ptr<Matcher> m = make_embree_matcher(r);
    m->prepare({GalleryItem{&face().tmpl, &face().registered}});
    return m;
  };
  static const std::unique_ptr<Matcher> closest = make(false), rays = make(true);
  return ray ? *rays : *closest;
}

using testing::probe_of;

// RMS over the probe points of |pose q - truth q|.
double pose_rms(const Scan& probe, const Eigen::Isometry3d& pose, const Eigen::Isometry3d& truth) {
  double sum = 0;
  for (const Eigen::Vector3f& q : probe.points) {
    sum += (pose * q.cast<double>() - truth * q.cast<double>()).squaredNorm();
  }
  return std::sqrt(sum / static_cast<double>(probe.points.size()));
}

class MatchEmbree : public ::testing::TestWithParam<bool> {};  // true: embree-ray

TEST_P(MatchEmbree, RecoversKnownOffsets) {
  const Matcher& m = matcher(GetParam());
  for (const float noise : {0.0f, 0.1f}) {
    for (const double offset : {2.0, 5.0, 10.0}) {
      if (noise > 0 && offset != 5.0) continue;  // noise once, at the middle offset
      const Eigen::Isometry3d motion = testing::rigid_offset(offset, offset);
      const Scan probe = probe_of(face().registered, motion, noise);
      ASSERT_GT(probe.points.size(), 2500u);
      const MatchResult r = m.match(probe, 0, Eigen::Isometry3d::Identity(), {});
      const double rms = pose_rms(probe, r.pose, motion.inverse());
      std::printf(
          "%s %.0f deg / %.0f mm, noise %.1f mm: pose RMS %.4f mm, %d iterations, "
          "RMS distance %.3f mm, inliers %.3f\n",
          m.name().c_str(), offset, offset, noise, rms, r.iterations, std::sqrt(r.mse_mm2),
          r.inlier_fraction);
      EXPECT_LT(rms, noise > 0 ? 0.05 : 0.01) << offset << " " << noise;
      EXPECT_TRUE(r.converged) << offset << " " << noise;
      EXPECT_GT(r.inlier_fraction, 0.95) << offset << " " << noise;
      EXPECT_LT(std::sqrt(r.mse_mm2), 0.01 + 1.5 * noise) << offset << " " << noise;
      EXPECT_GT(r.score, 0);
    }
  }
}

TEST_P(MatchEmbree, FarProbeFindsNothing) {
  Eigen::Isometry3d far = Eigen::Isometry3d::Identity();
  far.translate(Eigen::Vector3d(0, 0, 500));  // 500 mm off: beyond any search radius
  const Scan probe = probe_of(face().registered, far);
  const MatchResult r = matcher(GetParam()).match(probe, 0, Eigen::Isometry3d::Identity(), {});
  EXPECT_EQ(r.inliers, 0u);
  EXPECT_EQ(r.iterations, 0);
  EXPECT_EQ(r.score, 0.0);
  EXPECT_TRUE(r.pose.isApprox(Eigen::Isometry3d::Identity()));
  const MatchResult e = matcher(GetParam()).match(Scan{}, 0, Eigen::Isometry3d::Identity(), {});
  EXPECT_EQ(e.inliers, 0u);  // an empty probe: nothing to do, no error
}

TEST_P(MatchEmbree, SameResultOnOneAndTwoThreads) {
  const Matcher& m = matcher(GetParam());
  const Scan probe = probe_of(face().registered, testing::rigid_offset(5, 5), 0.1f);
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  const MatchResult one = m.match(probe, 0, Eigen::Isometry3d::Identity(), {});
  omp_set_num_threads(2);
  const MatchResult two = m.match(probe, 0, Eigen::Isometry3d::Identity(), {});
  const std::vector<MatchResult> batch =
      m.match_batch({&probe},
                    {MatchPair{0, 0, Eigen::Isometry3d::Identity()},
                     MatchPair{0, 0, Eigen::Isometry3d::Identity()}},
                    {});
  omp_set_num_threads(threads);
  for (const MatchResult* r : {&two, &batch[0], &batch[1]}) {
    EXPECT_EQ(r->pose.matrix(), one.pose.matrix());
    EXPECT_EQ(r->iterations, one.iterations);
    EXPECT_EQ(r->inliers, one.inliers);
    EXPECT_EQ(r->mse_mm2, one.mse_mm2);
    EXPECT_EQ(r->histogram, one.histogram);
    EXPECT_EQ(r->score, one.score);
  }
}

INSTANTIATE_TEST_SUITE_P(Both, MatchEmbree, ::testing::Bool(),
                         [](const ::testing::TestParamInfo<bool>& i) {
                           return i.param ? "Ray" : "Closest";
                         });

TEST(MatchEmbreeErrors, NamesAndRegistry) {
  EXPECT_EQ(make_matcher("embree-closest")->name(), "embree-closest");
  EXPECT_EQ(make_matcher("embree-ray")->name(), "embree-ray");
}

TEST(MatchEmbreeErrors, GalleryWithoutMesh) {
  Scan points = face().registered;
  points.triangles.clear();
  for (const bool ray : {false, true}) {
    const auto m = make_embree_matcher(ray);
    const std::string name = ray ? "embree-ray" : "embree-closest";
    expect_error(
        [&] {
          m->prepare(
              {GalleryItem{&face().tmpl, &face().registered}, GalleryItem{&face().tmpl, &points}});
        },
        ErrorKind::kUsage,
        name + ": gallery item 1 has no triangles (the Embree " + "matchers need the gallery mesh");
    expect_error(
        [&] {
          m->prepare({GalleryItem{&face().tmpl, nullptr}});
        },
        ErrorKind::kUsage,
        name + ": gallery item 0 has no scan (the Embree matchers need the gallery mesh");
    m->prepare({});
    expect_error([&] { m->match(Scan{}, 0, Eigen::Isometry3d::Identity(), {}); }, ErrorKind::kUsage,
                 "gallery item 0 out of range (0 prepared)");
  }
}

TEST(MatchEmbreeErrors, RayProbeWithoutNormals) {
  Scan bare = probe_of(face().registered, Eigen::Isometry3d::Identity());
  bare.normals.clear();
  expect_error([&] { matcher(true).match(bare, 0, Eigen::Isometry3d::Identity(), {}); },
               ErrorKind::kUsage, "embree-ray: the probe has 0 normals for");
  // The closest point needs no probe normals.
  const MatchResult r = matcher(false).match(bare, 0, Eigen::Isometry3d::Identity(), {});
  EXPECT_GT(r.inlier_fraction, 0.95);
}

}  // namespace
}  // namespace mpuface
