// "adaptive-cpu" on real templates of synthetic faces: known offsets of a template's own
// registered scan are undone, a probe off the template finds nothing, and another capture of a
// subject scores higher against its own template than against other subjects'.
#include <chrono>
#include <cstdio>

#include <gtest/gtest.h>
#include <omp.h>

#include "bake/bake.hpp"
#include "enroll/enroll.hpp"
#include "face/crop.hpp"
#include "face/landmarks.hpp"
#include "geometry/preprocess.hpp"
#include "match/matchers.hpp"
#include "match_test_util.hpp"
#include "mpuface/error.hpp"
#include "synth/capture.hpp"

namespace mpuface {
namespace {

constexpr int kSubjects = 3;
constexpr std::uint64_t kSeed = 9;

const synth::FaceModel& model() {
  static const synth::FaceModel m = synth::subdivide(synth::builtin_face_model());
  return m;
}

Scan gavab_capture(int subject, const std::string& category) {
  return synth::capture_scan(model(), synth::make_preset("gavabdb"), kSeed, subject, category).scan;
}

// Templates of subjects 1..kSubjects from their frontal1 captures, built once.
const std::vector<EnrollResult>& enrolled() {
  static const std::vector<EnrollResult> all = [] {
    std::vector<EnrollResult> v;
    for (int s = 1; s <= kSubjects; ++s) {
      v.push_back(build_template(gavab_capture(s, "frontal1"), "frontal1.ply", 0));
    }
    return v;
  }();
  return all;
}

const Matcher& matcher() {
  static const std::unique_ptr<Matcher> m = [] {
    std::unique_ptr<Matcher> x = make_adaptive_cpu_matcher();
    std::vector<GalleryItem> items;
    for (const EnrollResult& e : enrolled()) items.push_back({&e.tmpl, &e.registered});
    x->prepare(items);
    return x;
  }();
  return *m;
}

Scan subsample(const Scan& s, std::size_t target = 3000) {
  return subsample_stride(s, target);
}

Eigen::Isometry3d offset(double degrees, double mm) {
  return testing::rigid_offset(degrees, mm);
}

// A probe from a capture in the canonical frame, as matching gets it: cleaned, landmarks on the
// coarse levels, cropped to the upper face.
Scan canonical_probe(const Scan& raw) {
  const Scan clean = clean_scan(raw, "probe", {});
  const LandmarkResult lm = locate_landmarks(clean, face_mpu_settings());
  EXPECT_TRUE(lm.ok()) << lm.reason;
  return subsample(crop_upper_face(clean, lm.to_canonical));
}

// RMS of |pose * probe_i - truth_i| (mm).
double rms_error(const Eigen::Isometry3d& pose, const Scan& probe, const Scan& truth) {
  double sum2 = 0;
  for (std::size_t i = 0; i < truth.points.size(); ++i) {
    sum2 += (pose * probe.points[i].cast<double>() - truth.points[i].cast<double>()).squaredNorm();
  }
  return std::sqrt(sum2 / static_cast<double>(truth.points.size()));
}

TEST(MatchAdaptiveCpu, UndoesKnownOffsets) {
  const Scan truth = subsample(enrolled()[0].registered);
  ASSERT_GT(truth.points.size(), 2500u);
  for (const CorrespondenceNormal mode :
       {CorrespondenceNormal::kSdfGradient, CorrespondenceNormal::kProbeNormal}) {
    IcpSettings s;
    s.normal = mode;
    for (const double mag : {0.0, 2.0, 5.0, 10.0}) {
      const Eigen::Isometry3d m = offset(mag, mag);
      const Scan probe = transform_scan(truth, m);
      const MatchResult r = matcher().match(probe, 0, Eigen::Isometry3d::Identity(), s);
      const double rms = rms_error(r.pose, probe, truth);
      if (mag > 0) {
        EXPECT_GT(rms_error(Eigen::Isometry3d::Identity(), probe, truth), mag / 2);  // it moved
      }
      std::printf(
          "mode %d offset %4.1f: rms %.4f mm, iterations %d, converged %d, inliers %.3f,"
          " mse %.4f mm2, score %.4f\n",
          static_cast<int>(mode), mag, rms, r.iterations, r.converged, r.inlier_fraction, r.mse_mm2,
          r.score);
      EXPECT_LT(rms, 0.1) << "mode " << static_cast<int>(mode) << " offset " << mag;
      EXPECT_TRUE(r.converged);
      if (mag == 0) {
        EXPECT_LT(r.mse_mm2, 0.05);
        EXPECT_GT(r.score, 0.95);
      }
    }
  }
}

TEST(MatchAdaptiveCpu, ProbeOffTheTemplateFindsNothing) {
  const Scan probe = subsample(enrolled()[0].registered);
  Eigen::Isometry3d far = Eigen::Isometry3d::Identity();
  far.translation() = Eigen::Vector3d(0, 0, 100);
  const MatchResult r = matcher().match(probe, 0, far, {});
  EXPECT_EQ(r.inliers, 0u);
  EXPECT_EQ(r.iterations, 0);
  EXPECT_FALSE(r.converged);
  EXPECT_EQ(r.score, 0.0);
  EXPECT_TRUE(r.pose.isApprox(far));
}

TEST(MatchAdaptiveCpu, OwnTemplateScoresHighest) {
  for (int subject = 1; subject <= 2; ++subject) {
    const Scan probe = canonical_probe(gavab_capture(subject, "frontal2"));
    std::vector<double> scores;
    for (std::size_t item = 0; item < enrolled().size(); ++item) {
      const MatchResult r = matcher().match(probe, item, Eigen::Isometry3d::Identity(), {});
      std::printf("probe %d vs template %zu: score %.4f, inliers %.3f, mse %.4f mm2, it %d\n",
                  subject, item + 1, r.score, r.inlier_fraction, r.mse_mm2, r.iterations);
      scores.push_back(r.score);
    }
    const std::size_t own = static_cast<std::size_t>(subject - 1);
    for (std::size_t item = 0; item < scores.size(); ++item) {
      if (item != own) {
        EXPECT_GT(scores[own], scores[item]) << subject << " vs " << item + 1;
      }
    }
  }
}

TEST(MatchAdaptiveCpu, SameResultOnOneAndTwoThreadsAndTiming) {
  const Scan probe = transform_scan(subsample(enrolled()[0].registered), offset(5, 5));
  const int threads = omp_get_max_threads();
  MatchResult results[2];
  for (int t = 1; t <= 2; ++t) {
    omp_set_num_threads(t);
    constexpr int kRuns = 5;
    const auto t0 = std::chrono::steady_clock::now();
    for (int k = 0; k < kRuns; ++k) {
      results[t - 1] = matcher().match(probe, 0, Eigen::Isometry3d::Identity(), {});
    }
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count() /
        kRuns;
    // Each iteration and the final statistics evaluate every point once.
    const double evals = static_cast<double>(probe.points.size()) * (results[t - 1].iterations + 1);
    std::printf(
        "threads %d: %.3f ms a match (%zu points, %d iterations), %.1f ns a correspondence\n", t,
        ms, probe.points.size(), results[t - 1].iterations, ms * 1e6 / evals);
  }
  omp_set_num_threads(threads);
  // For scale: the sampler alone on the final points, one thread.
  const Scan moved = transform_scan(probe, results[0].pose);
  const auto t0 = std::chrono::steady_clock::now();
  float sink = 0;
  for (int k = 0; k < 20; ++k) {
    for (const Eigen::Vector3f& p : moved.points) sink += sample(enrolled()[0].tmpl.grid, p).value;
  }
  const double ns =
      std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count() /
      (20.0 * static_cast<double>(moved.points.size()));
  std::printf("sampler alone: %.1f ns a sample (checksum %.1f)\n", ns, sink);
  EXPECT_TRUE(results[0].pose.matrix() == results[1].pose.matrix());
  EXPECT_EQ(results[0].iterations, results[1].iterations);
  EXPECT_EQ(results[0].mse_mm2, results[1].mse_mm2);
}

TEST(MatchAdaptiveCpu, RejectsBadArguments) {
  EXPECT_EQ(matcher().name(), "adaptive-cpu");
  const Scan probe = subsample(enrolled()[0].registered);
  EXPECT_THROW(matcher().match(probe, 99, Eigen::Isometry3d::Identity(), {}), Error);
  Scan bare = probe;
  bare.normals.clear();
  IcpSettings s;
  s.normal = CorrespondenceNormal::kProbeNormal;
  EXPECT_THROW(matcher().match(bare, 0, Eigen::Isometry3d::Identity(), s), Error);
  EXPECT_GT(matcher().match(bare, 0, Eigen::Isometry3d::Identity(), {}).inliers, 0u);
}

}  // namespace
}  // namespace mpuface
