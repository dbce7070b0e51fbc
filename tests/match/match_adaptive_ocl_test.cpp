// "adaptive" (OpenCL) against adaptive-cpu, on every OpenCL device present and several kernel
// variants: random pairs in both normal modes (pose, score, counts, histogram), and the edge
// cases of a batch (empty, one point, nothing inside, a gallery of one, mixed, reordered, bad
// indices). The samplers' oracle test is match_adaptive_ocl_sampler_test.cpp.
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "match_adaptive_ocl_fixture.hpp"
#include "match_test_util.hpp"
#include "template_apron.h"
#include "test_util.hpp"

namespace mpuface {
namespace {

using namespace ocl_test;
using testing::expect_error;

struct PoseDiff {
  double translation = 0, rotation = 0, points = 0;
};

PoseDiff pose_diff(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, const Scan& probe) {
  PoseDiff d;
  d.translation = (a.translation() - b.translation()).norm();
  d.rotation = Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle();
  for (const Eigen::Vector3f& p : probe.points) {
    d.points = std::max(d.points, (a * p.cast<double>() - b * p.cast<double>()).norm());
  }
  return d;
}

// The device result against the oracle's: pose, score, counts and histogram.
void expect_same(const MatchResult& got, const MatchResult& want, const Scan& probe,
                 const std::string& what) {
  const PoseDiff d = pose_diff(got.pose, want.pose, probe);
  EXPECT_LT(d.translation, 1e-3) << what;
  EXPECT_LT(d.points, 1e-3) << what;
  EXPECT_LT(d.rotation, 1e-4) << what;
  EXPECT_NEAR(got.score, want.score, 1e-4 * std::max(1e-3, want.score)) << what;
  EXPECT_NEAR(got.weighted_fraction, want.weighted_fraction, 1e-4) << what;
  EXPECT_NEAR(got.weighted_mse_mm2, want.weighted_mse_mm2, 1e-4 * std::max(1.0, want.mse_mm2))
      << what;
  EXPECT_EQ(got.iterations, want.iterations) << what;
  EXPECT_EQ(got.converged, want.converged) << what;
  EXPECT_NEAR(double(got.inliers), double(want.inliers), 2.0) << what;
  ASSERT_EQ(got.histogram.size(), want.histogram.size()) << what;
  int moved = 0;
  for (std::size_t b = 0; b < want.histogram.size(); ++b) {
    moved += std::abs(int(got.histogram[b]) - int(want.histogram[b]));
  }
  // A point whose |d| lies within float rounding of a bin edge lands on either side (the device
  // works in float): each such flip moves 2 counts. Allow one flip plus one per 1,000 inliers.
  const int allowed = 2 * (1 + static_cast<int>(want.inliers / 1000));
  EXPECT_LE(moved, allowed) << what << ": histogram differs in " << moved << " counts";
}

// Random pairs (every probe against every template, two random offsets each, both normal
// modes, and the height weighting in the alignment too) on every device and kernel variant
// against adaptive-cpu.
TEST(MatchAdaptiveOcl, IcpMatchesAdaptiveCpu) {
  std::vector<Scan> probes;
  for (const EnrollResult& e : enrolled()) probes.push_back(subsample(e.registered));
  std::vector<const Scan*> batch;
  for (const Scan& p : probes) batch.push_back(&p);
  std::mt19937 rng(23);
  std::vector<MatchPair> pairs;
  for (std::size_t p = 0; p < probes.size(); ++p) {
    for (std::size_t item = 0; item < enrolled().size(); ++item) {
      for (int r = 0; r < 2; ++r) pairs.push_back({p, item, random_offset(rng, 10, 10)});
    }
  }
  struct Variant {
    CorrespondenceNormal normal;
    bool weighted_alignment;
  };
  for (const Variant v : {Variant{CorrespondenceNormal::kSdfGradient, false},
                          Variant{CorrespondenceNormal::kProbeNormal, false},
                          Variant{CorrespondenceNormal::kSdfGradient, true}}) {
    IcpSettings s;
    s.normal = v.normal;
    s.weighting.alignment = v.weighted_alignment;
    const int mode = int(v.normal) + (v.weighted_alignment ? 10 : 0);
    const std::vector<MatchResult> want = cpu().match_batch(batch, pairs, s);
    for (const cl::DeviceInfo& device : devices()) {
      for (const OclIcpTuning& t : tunings()) {
        const std::vector<MatchResult> got = ocl(device, t).match_batch(batch, pairs, s);
        double worst_t = 0, worst_r = 0, worst_p = 0, inlier_diff = 0;
        int same_hist = 0;
        for (std::size_t i = 0; i < pairs.size(); ++i) {
          const Scan& probe = probes[pairs[i].probe];
          const PoseDiff d = pose_diff(got[i].pose, want[i].pose, probe);
          worst_t = std::max(worst_t, d.translation);
          worst_r = std::max(worst_r, d.rotation);
          worst_p = std::max(worst_p, d.points);
          inlier_diff =
              std::max(inlier_diff, std::abs(double(got[i].inliers) - double(want[i].inliers)));
          same_hist += got[i].histogram == want[i].histogram;
          expect_same(
              got[i], want[i], probe,
              label(device, t) + " mode " + std::to_string(mode) + " pair " + std::to_string(i));
        }
        std::printf(
            "%s mode %d: %zu pairs, worst |dt| %.2g mm, |dR| %.2g rad, max |dp| %.2g mm, "
            "inliers differ by <= %.0f, %d identical histograms\n",
            label(device, t).c_str(), mode, pairs.size(), worst_t, worst_r, worst_p, inlier_diff,
            same_hist);
      }
    }
  }
}

TEST(MatchAdaptiveOcl, EdgeCases) {
  const Scan probe = subsample(enrolled()[0].registered);
  for (const cl::DeviceInfo& device : devices()) {
    for (const OclIcpTuning& t : tunings()) {
      const Matcher& m = ocl(device, t);
      EXPECT_EQ(m.name(), "adaptive");
      EXPECT_TRUE(m.match_batch({}, {}, {}).empty());
      // A probe entirely outside the template: nothing to match, the pose stays where it was.
      Eigen::Isometry3d far = Eigen::Isometry3d::Identity();
      far.translation() = Eigen::Vector3d(0, 0, 100);
      const MatchResult out = m.match(probe, 0, far, {});
      EXPECT_EQ(out.inliers, 0u);
      EXPECT_EQ(out.iterations, 0);
      EXPECT_FALSE(out.converged);
      EXPECT_EQ(out.score, 0.0);
      EXPECT_TRUE(out.pose.matrix() == far.matrix());
      // Every point rejected by a tiny tolerance; a single point; no point at all; no
      // iteration and one histogram bin over a zero range (statistics at the initial pose).
      IcpSettings tiny;
      tiny.tolerance_start_mm = tiny.tolerance_end_mm = 1e-6;
      IcpSettings none_run;
      none_run.max_iterations = 0;
      none_run.histogram_bins = 1;
      none_run.histogram_max_mm = 0;
      Scan one;
      one.points = {probe.points[probe.points.size() / 2]};
      one.normals = {probe.normals[probe.normals.size() / 2]};
      const Scan none;
      const std::vector<std::pair<const Scan*, IcpSettings>> cases = {
          {&probe, tiny}, {&one, {}}, {&one, tiny}, {&none, {}}, {&probe, none_run}};
      for (const auto& [scan, settings] : cases) {
        const MatchResult got = m.match(*scan, 1, Eigen::Isometry3d::Identity(), settings);
        const MatchResult want = cpu().match(*scan, 1, Eigen::Isometry3d::Identity(), settings);
        expect_same(got, want, *scan, label(device, t) + " edge case");
        EXPECT_EQ(got.inliers, want.inliers);
        EXPECT_EQ(got.iterations, 0);
      }
      // A single point with min_inliers = 1: an underdetermined step stays finite.
      IcpSettings loose;
      loose.min_inliers = 1;
      const MatchResult single = m.match(one, 0, Eigen::Isometry3d::Identity(), loose);
      EXPECT_TRUE(single.pose.matrix().allFinite());
      // A gallery of one gives what the same template gives in the full gallery.
      auto lone = make_adaptive_ocl_matcher(MatcherOptions{std::to_string(device.index), 0}, t);
      lone->prepare({gallery()[2]});
      const Eigen::Isometry3d start = testing::rigid_offset(5, 5);
      const MatchResult a = lone->match(probe, 0, start, {});
      const MatchResult b = m.match(probe, 2, start, {});
      EXPECT_TRUE(a.pose.matrix() == b.pose.matrix());
      EXPECT_EQ(a.score, b.score);
      // Bad indices and arguments.
      expect_error([&] { m.match(probe, 3, start, {}); }, ErrorKind::kUsage, "gallery item 3");
      expect_error(
          [&] {
            m.match_batch({&probe}, {MatchPair{1, 0, start}}, {});
          },
          ErrorKind::kUsage, "names probe 1");
      expect_error(
          [&] {
            m.match_batch({nullptr}, {MatchPair{0, 0, start}}, {});
          },
          ErrorKind::kUsage, "names probe 0");
      expect_error(
          [&] {
            lone->prepare({GalleryItem{nullptr, nullptr}});
          },
          ErrorKind::kUsage, "gallery item 0 has no template");
      Scan bare = probe;
      bare.normals.clear();
      IcpSettings by_probe;
      by_probe.normal = CorrespondenceNormal::kProbeNormal;
      expect_error([&] { m.match(bare, 0, start, by_probe); }, ErrorKind::kUsage, "need normals");
    }
  }
}

TEST(MatchAdaptiveOcl, BatchEqualsOneByOneInAnyOrder) {
  std::vector<Scan> probes;
  for (const EnrollResult& e : enrolled()) probes.push_back(subsample(e.registered, 1500));
  std::vector<const Scan*> batch;
  for (const Scan& p : probes) batch.push_back(&p);
  std::mt19937 rng(5);
  std::vector<MatchPair> pairs;
  for (int i = 0; i < 24; ++i) {
    pairs.push_back({rng() % probes.size(), rng() % enrolled().size(), random_offset(rng, 8, 8)});
  }
  for (const cl::DeviceInfo& device : devices()) {
    for (const OclIcpTuning& t : tunings()) {
      const Matcher& m = ocl(device, t);
      const std::vector<MatchResult> all = m.match_batch(batch, pairs, {});
      std::vector<std::size_t> order(pairs.size());
      for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
      std::shuffle(order.begin(), order.end(), rng);
      std::vector<MatchPair> shuffled;
      for (const std::size_t i : order) shuffled.push_back(pairs[i]);
      const std::vector<MatchResult> again = m.match_batch(batch, shuffled, {});
      for (std::size_t k = 0; k < order.size(); ++k) {
        const std::size_t i = order[k];
        const MatchResult one =
            m.match(probes[pairs[i].probe], pairs[i].item, pairs[i].initial, {});
        for (const MatchResult* r : {&again[k], &one}) {
          EXPECT_TRUE(r->pose.matrix() == all[i].pose.matrix())
              << label(device, t) << " pair " << i;
          EXPECT_EQ(r->iterations, all[i].iterations);
          EXPECT_EQ(r->inliers, all[i].inliers);
          EXPECT_EQ(r->mse_mm2, all[i].mse_mm2);
          EXPECT_EQ(r->histogram, all[i].histogram);
        }
      }
    }
  }
}

}  // namespace
}  // namespace mpuface
