// Landmark evaluation against a synthetic dataset's truth (host/eval/landmark_eval.hpp).
// No accuracy is asserted here: these tests check the bookkeeping, so they hold for any detector.
#include <cmath>
#include <set>

#include <gtest/gtest.h>

#include "eval/landmark_eval.hpp"
#include "synth/dataset.hpp"
#include "test_util.hpp"

namespace mpuface {
namespace {

TEST(LandmarkEvalStats, PercentilesOfKnownVectors) {
  EXPECT_DOUBLE_EQ(median({3.0}), 3.0);
  EXPECT_DOUBLE_EQ(median({5.0, 1.0, 3.0}), 3.0);
  EXPECT_DOUBLE_EQ(median({4.0, 1.0, 3.0, 2.0}), 2.5);
  std::vector<double> hundred_one;
  for (int i = 100; i >= 0; --i) hundred_one.push_back(i);
  EXPECT_DOUBLE_EQ(percentile(hundred_one, 95), 95.0);
  EXPECT_DOUBLE_EQ(percentile(hundred_one, 0), 0.0);
  EXPECT_DOUBLE_EQ(percentile(hundred_one, 100), 100.0);
  // 20 values 1..20: rank 0.95 * 19 = 18.05, between 19 and 20.
  std::vector<double> twenty;
  for (int i = 1; i <= 20; ++i) twenty.push_back(i);
  EXPECT_NEAR(percentile(twenty, 95), 19.05, 1e-12);
  EXPECT_TRUE(std::isnan(median({})));
  EXPECT_TRUE(std::isnan(percentile({}, 95)));
}

ManifestEntry truth_entry() {
  ManifestEntry e;
  e.path = "cara1_frontal1.ply";
  e.category = "frontal1";
  e.landmarks["nose_tip"] = Eigen::Vector3f(0, 0, 0);
  e.landmarks["right_eye_inner"] = Eigen::Vector3f(-17, 30, -30);
  e.landmarks["left_eye_inner"] = std::nullopt;  // unseen
  return e;
}

LandmarkResult detection(LandmarkMethod method, double nose_error_mm) {
  LandmarkResult r;
  r.method = method;
  r.nose_tip = {Eigen::Vector3d(nose_error_mm, 0, 0), 0.9, true};
  r.right_eye_inner = {Eigen::Vector3d(-17, 31, -30), 0.8, true};
  r.left_eye_inner = {Eigen::Vector3d(17, 30, -30), 0.8, true};
  return r;
}

TEST(LandmarkEvalStats, ScoresAgainstSeenTruthOnly) {
  const ScanLandmarkRecord ok =
      score_landmarks(truth_entry(), detection(LandmarkMethod::kHk, 3), 10);
  ASSERT_TRUE(ok.error_mm[0] && ok.error_mm[1]);
  EXPECT_NEAR(*ok.error_mm[0], 3.0, 1e-9);
  EXPECT_NEAR(*ok.error_mm[1], 1.0, 1e-9);
  EXPECT_FALSE(ok.error_mm[2]);  // truth unseen: not measured
  EXPECT_FALSE(ok.gross);
  EXPECT_TRUE(score_landmarks(truth_entry(), detection(LandmarkMethod::kFallback, 12), 10).gross);
  LandmarkResult none;
  none.reason = "no peak";
  const ScanLandmarkRecord failed = score_landmarks(truth_entry(), none, 10);
  EXPECT_TRUE(failed.gross);
  EXPECT_FALSE(failed.error_mm[0]);
  EXPECT_EQ(failed.reason, "no peak");

  const ScanLandmarkRecord fallback =
      score_landmarks(truth_entry(), detection(LandmarkMethod::kFallback, 1), 10);
  const CategoryLandmarkStats st = summarize_landmarks("frontal1", {&ok, &failed, &fallback});
  EXPECT_EQ(st.scans, 3u);
  EXPECT_EQ(st.gross_failures, 1u);
  EXPECT_EQ(st.failed, 1u);
  EXPECT_EQ(st.fallbacks, 1u);
  EXPECT_NEAR(st.gross_failure_rate, 1.0 / 3.0, 1e-12);
  EXPECT_EQ(st.landmarks[0].count, 2u);
  EXPECT_NEAR(st.landmarks[0].median_mm, 2.0, 1e-9);
  EXPECT_NEAR(st.landmarks[0].max_mm, 3.0, 1e-9);
  EXPECT_EQ(st.landmarks[2].count, 0u);
  EXPECT_TRUE(std::isnan(st.landmarks[2].median_mm));
  EXPECT_EQ(summarize_landmarks("x", {}).gross_failure_rate, 0.0);
}

void expect_consistent(const CategoryLandmarkStats& st) {
  EXPECT_LE(st.gross_failures, st.scans);
  EXPECT_LE(st.failed, st.gross_failures);
  EXPECT_LE(st.fallbacks + st.failed, st.scans);
  EXPECT_GE(st.gross_failure_rate, 0.0);
  EXPECT_LE(st.gross_failure_rate, 1.0);
  EXPECT_GT(st.ms_per_scan, 0.0);
  for (const ErrorStats& e : st.landmarks) {
    EXPECT_LE(e.count, st.scans);
    if (e.count) {
      EXPECT_LE(e.median_mm, e.p95_mm);
    }
  }
}

TEST(LandmarkEval, EndToEndOnATinyDataset) {
  synth::SynthSettings synth;
  synth.subjects = 2;
  synth.seed = 11;
  synth.preset = "clean";
  synth.categories = {"frontal1", "sonrisa"};
  synth.out = testing::temp_dir("");
  synth::generate_dataset(synth);

  LandmarkEvalSettings s;
  s.threads = 2;
  std::size_t calls = 0, total = 0;
  const LandmarkEvalReport r =
      evaluate_landmarks(resolve_manifest(synth.out), s, [&](std::size_t done, std::size_t n) {
        EXPECT_EQ(done, calls);  // 0 first, then one call a scan, serialised
        ++calls;
        total = n;
      });
  EXPECT_EQ(calls, 5u);
  EXPECT_EQ(total, 4u);
  ASSERT_EQ(r.scans.size(), 4u);
  ASSERT_EQ(r.categories.size(), 2u);
  EXPECT_EQ(r.categories[0].category, "frontal1");
  EXPECT_EQ(r.categories[1].category, "sonrisa");
  EXPECT_EQ(r.categories[0].scans, 2u);
  EXPECT_EQ(r.all.scans, 4u);
  EXPECT_EQ(r.all.category, "all");
  EXPECT_EQ(r.all.gross_failures, r.categories[0].gross_failures + r.categories[1].gross_failures);
  EXPECT_GT(r.seconds, 0.0);
  expect_consistent(r.all);
  for (const CategoryLandmarkStats& c : r.categories) expect_consistent(c);
  std::set<std::string> paths;
  for (const ScanLandmarkRecord& rec : r.scans) {
    paths.insert(rec.path);
    EXPECT_GT(rec.ms, 0.0) << rec.path;
    if (rec.method == LandmarkMethod::kNone) {
      EXPECT_TRUE(rec.gross);
      EXPECT_FALSE(rec.reason.empty()) << rec.path;
    }
  }
  EXPECT_EQ(paths.size(), 4u);
  EXPECT_EQ(r.scans[0].path, "cara1_frontal1.ply");  // manifest order

  // Only one category, and the same records for it as in the full run, in the same order.
  s.categories = {"sonrisa"};
  s.threads = 1;
  const LandmarkEvalReport one = evaluate_landmarks(synth.out / "manifest.csv", s);
  ASSERT_EQ(one.categories.size(), 1u);
  EXPECT_EQ(one.scans.size(), 2u);
  EXPECT_EQ(one.scans[0].path, r.scans[1].path);
  EXPECT_EQ(one.scans[0].method, r.scans[1].method);

  s.categories = {"arriba"};
  testing::expect_error([&] { evaluate_landmarks(synth.out / "manifest.csv", s); },
                        ErrorKind::kUsage, "no rows with category 'arriba'");
}

TEST(LandmarkEval, BadManifestPathNamesIt) {
  const std::filesystem::path dir = testing::temp_dir("");
  testing::expect_error([&] { evaluate_landmarks(resolve_manifest(dir / "nowhere")); },
                        ErrorKind::kIo, "nowhere");
  // A folder without manifest.csv: the error names the manifest it looked for.
  testing::expect_error([&] { evaluate_landmarks(resolve_manifest(dir)); }, ErrorKind::kIo,
                        "manifest.csv");
  // A row whose scan file is missing stops the evaluation with that file's name.
  testing::write_file(dir / "manifest.csv",
                      "subject,role,category,path\ncara1,gallery,frontal1,missing_scan.ply\n");
  testing::expect_error([&] { evaluate_landmarks(dir / "manifest.csv"); }, ErrorKind::kIo,
                        "missing_scan.ply");
}

}  // namespace
}  // namespace mpuface
