// The naive peer "kdtree-centroid" (match/kdtree_centroid.hpp) against what it must do: bring a
// moved copy of a raw synthetic capture back (the oracle: the motion is known), score a genuine
// pair above an impostor, ignore whatever lies more than 120 mm behind the point nearest the
// camera, and refuse empty or too small scans with a clear error.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <utility>

#include <gtest/gtest.h>

#include "match/kdtree_centroid.hpp"
#include "match/matchers.hpp"
#include "match_test_util.hpp"
#include "mpuface/error.hpp"
#include "synth/capture.hpp"
#include "synth/face_model.hpp"
#include "test_util.hpp"

namespace mpuface {
namespace {

using testing::expect_error;

// A raw gavabdb-preset capture of the built-in face (scanner frame: +z towards the camera).
const Scan& centroid_raw_capture(int subject, const std::string& category) {
  static const synth::FaceModel model = synth::subdivide(synth::builtin_face_model());
  static std::map<std::pair<int, std::string>, Scan> scans;
  Scan& s = scans[{subject, category}];
  if (s.empty()) {
    s = synth::capture_scan(model, synth::make_preset("gavabdb"), 11, subject, category).scan;
  }
  return s;
}

Scan centroid_moved(const Scan& s, const Eigen::Isometry3d& m) {
  const Eigen::Isometry3f f = m.cast<float>();
  Scan out;
  for (const Eigen::Vector3f& p : s.points) out.points.push_back(f * p);
  for (const Eigen::Vector3f& n : s.normals) out.normals.push_back(f.linear() * n);
  return out;
}

// Matches raw probe `a` against raw gallery scan `b`, both through the matcher's preparation.
MatchResult centroid_match(const Scan& a, const Scan& b) {
  const Scan probe = prepare_centroid_scan(a, "probe");
  const Scan gallery = prepare_centroid_scan(b, "gallery");
  const auto m = make_matcher("kdtree-centroid");
  m->prepare({GalleryItem{nullptr, &gallery}});
  return m->match(probe, 0, Eigen::Isometry3d::Identity(), IcpSettings{});
}

TEST(MatchKdtreeCentroid, InTheMatcherTable) {
  EXPECT_TRUE(matcher_raw_scans("kdtree-centroid"));
  EXPECT_FALSE(matcher_raw_scans("kdtree"));
  EXPECT_FALSE(matcher_info("kdtree-centroid").in_engine);
  EXPECT_EQ(make_matcher("kdtree-centroid")->name(), "kdtree-centroid");
}

TEST(MatchKdtreeCentroid, PreparationCutsGridsAndKeepsNormals) {
  const Scan& raw = centroid_raw_capture(1, "frontal1");
  const Scan s = prepare_centroid_scan(raw, "cara1_frontal1");
  std::printf("%zu raw points -> %zu prepared\n", raw.points.size(), s.points.size());
  ASSERT_EQ(s.normals.size(), s.points.size());
  EXPECT_GT(s.points.size(), 1000u);
  EXPECT_LT(s.points.size(), raw.points.size() / 3);  // 0.8 mm samples onto a 2.5 mm grid
  float top = raw.points.front().z();
  Eigen::Vector3f apex = raw.points.front();
  for (const Eigen::Vector3f& p : raw.points) {
    if (p.z() > top) top = p.z(), apex = p;
  }
  for (std::size_t i = 0; i < s.points.size(); ++i) {
    // A centroid of points within 120 mm of the apex is within 120 mm of it too.
    ASSERT_LE((s.points[i] - apex).norm(), 120.0f + 1e-3f);
    ASSERT_NEAR(s.normals[i].norm(), 1.0f, 1e-4f);
  }
  // Without normals they are estimated (PCA, towards the camera).
  Scan bare = raw;
  bare.normals.clear();
  const Scan est = prepare_centroid_scan(bare, "bare");
  ASSERT_EQ(est.points, s.points);
  ASSERT_EQ(est.normals.size(), est.points.size());
  double agree = 0;
  for (std::size_t i = 0; i < est.points.size(); ++i) agree += est.normals[i].dot(s.normals[i]);
  EXPECT_GT(agree / static_cast<double>(est.points.size()), 0.9);
}

// The oracle: a copy of the capture moved by a known motion is registered back onto it (the
// recovered pose undoes the motion, the residual is the 2.5 mm grids' sampling floor), and its
// score beats an impostor's while a genuine second capture scores between the two.
TEST(MatchKdtreeCentroid, RegistersAMovedCopyBackAndRanksGenuineFirst) {
  const Scan& gallery = centroid_raw_capture(1, "frontal1");
  const Eigen::Isometry3d motion = testing::rigid_offset(8.0, 40.0);
  const MatchResult r = centroid_match(centroid_moved(gallery, motion), gallery);
  double sum = 0;
  const Scan probe = prepare_centroid_scan(centroid_moved(gallery, motion), "probe");
  for (const Eigen::Vector3f& q : probe.points) {
    sum += (r.pose * q.cast<double>() - motion.inverse() * q.cast<double>()).squaredNorm();
  }
  const double pose_rms = std::sqrt(sum / static_cast<double>(probe.points.size()));
  std::printf("moved copy: pose RMS %.3f mm, inlier RMSE %.3f mm, fitness %.3f, %d iterations\n",
              pose_rms, std::sqrt(r.mse_mm2), r.inlier_fraction, r.iterations);
  EXPECT_LT(pose_rms, 1.0);
  EXPECT_LT(std::sqrt(r.mse_mm2), 1.2);
  EXPECT_GT(r.inlier_fraction, 0.9);
  EXPECT_NEAR(r.score, 1.0 / (1.0 + r.mse_mm2), 1e-12);

  const MatchResult genuine = centroid_match(centroid_raw_capture(1, "frontal2"), gallery);
  const MatchResult impostor = centroid_match(centroid_raw_capture(2, "frontal1"), gallery);
  std::printf("genuine RMSE %.3f mm (fitness %.3f), impostor RMSE %.3f mm (fitness %.3f)\n",
              std::sqrt(genuine.mse_mm2), genuine.inlier_fraction, std::sqrt(impostor.mse_mm2),
              impostor.inlier_fraction);
  EXPECT_LT(genuine.mse_mm2, impostor.mse_mm2);
  EXPECT_GT(genuine.score, impostor.score);
  EXPECT_GE(r.score, genuine.score);
}

// A wall 200 mm behind the nose (a background the camera also saw) is outside the cut: the
// prepared scan and the score are exactly those without it.
TEST(MatchKdtreeCentroid, IgnoresPointsFarBehindTheNearestOne) {
  const Scan& face = centroid_raw_capture(1, "frontal2");
  float top = face.points.front().z();
  for (const Eigen::Vector3f& p : face.points) top = std::max(top, p.z());
  Scan walled = face;
  for (float x = -250; x <= 250; x += 2) {
    for (float y = -250; y <= 250; y += 2) {
      walled.points.emplace_back(x, y, top - 200.0f);
      walled.normals.emplace_back(0.0f, 0.0f, 1.0f);
    }
  }
  EXPECT_EQ(prepare_centroid_scan(walled, "walled").points,
            prepare_centroid_scan(face, "face").points);
  const Scan& gallery = centroid_raw_capture(1, "frontal1");
  const MatchResult with = centroid_match(walled, gallery);
  const MatchResult without = centroid_match(face, gallery);
  EXPECT_EQ(with.score, without.score);
  EXPECT_EQ(with.inlier_fraction, without.inlier_fraction);
  // The same wall 100 mm behind is inside the cut, and changes the result.
  Scan near = face;
  for (float x = -60; x <= 60; x += 2) {
    for (float y = -60; y <= 60; y += 2) near.points.emplace_back(x, y, top - 100.0f);
  }
  near.normals.clear();
  EXPECT_GT(prepare_centroid_scan(near, "near").points.size(),
            prepare_centroid_scan(face, "face").points.size());
}

TEST(MatchKdtreeCentroid, EmptyOrTooFewPointsAreClearErrors) {
  expect_error([] { prepare_centroid_scan(Scan{}, "empty.ply"); }, ErrorKind::kParse,
               "empty.ply: kdtree-centroid: the scan has no points");
  Scan few;
  for (int i = 0; i < 50; ++i) few.points.emplace_back(3.0f * i, 0.0f, 0.0f);
  expect_error([&] { prepare_centroid_scan(few, "few.ply"); }, ErrorKind::kParse,
               "few.ply: kdtree-centroid: 41 points within 120 mm");
  // Points far from the nearest one do not count.
  Scan far = few;
  far.points.resize(10);
  for (int i = 0; i < 500; ++i) far.points.emplace_back(0.0f, 0.1f * i, -500.0f);
  expect_error([&] { prepare_centroid_scan(far, "far.ply"); }, ErrorKind::kParse,
               "need at least 100");

  const auto m = make_matcher("kdtree-centroid");
  expect_error([&] { m->prepare({GalleryItem{}}); }, ErrorKind::kUsage,
               "gallery item 0 has no scan");
  const Scan none;
  expect_error(
      [&] {
        m->prepare({GalleryItem{nullptr, &none}});
      },
      ErrorKind::kParse, "gallery item 0 has 0 points (need at least 100)");
  const Scan gallery = prepare_centroid_scan(centroid_raw_capture(1, "frontal1"), "gallery");
  m->prepare({GalleryItem{nullptr, &gallery}});
  Scan tiny;
  tiny.points.assign(gallery.points.begin(), gallery.points.begin() + 20);
  tiny.normals.assign(gallery.normals.begin(), gallery.normals.begin() + 20);
  expect_error([&] { m->match(tiny, 0, Eigen::Isometry3d::Identity(), {}); }, ErrorKind::kParse,
               "the probe has 20 points (need at least 100)");
  expect_error([&] { m->match(gallery, 1, Eigen::Isometry3d::Identity(), {}); }, ErrorKind::kUsage,
               "gallery item 1 out of range");
}

}  // namespace
}  // namespace mpuface
