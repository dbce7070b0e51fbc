// Error rates on hand-made score matrices: mate ranks with ties, NaN rows and probes
// without a mate, CMC, every DET point, EER and FNMR at FMR worked out by hand in the comments;
// score histograms. Clopper-Pearson is in eval_clopper_pearson_test.cpp.
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "eval/metrics.hpp"
#include "test_util.hpp"

namespace mpuface::eval {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// One template per subject, named "<subject>_g"; probes "<subject>_p<row>".
ScoreMatrix matrix(const std::vector<std::string>& probes, const std::vector<std::string>& gallery,
                   std::vector<double> scores) {
  ScoreMatrix m;
  for (std::size_t i = 0; i < probes.size(); ++i) {
    m.probe_subjects.push_back(probes[i]);
    m.probe_labels.push_back(probes[i] + "_p" + std::to_string(i));
  }
  for (const std::string& s : gallery) {
    m.gallery_subjects.push_back(s);
    m.gallery_labels.push_back(s + "_g");
  }
  m.scores = std::move(scores);
  return m;
}

//        a    b    c
//   pa  0.9  0.5  0.1   mate 0.9 best           -> rank 1, best impostor b 0.5
//   pb  0.7  0.6  0.2   a 0.7 >= mate 0.6       -> rank 2, best impostor a 0.7
//   pc  0.3  0.4  0.4   b ties the mate at 0.4  -> rank 2 (ties count against the mate)
ScoreMatrix three_by_three() {
  return matrix({"a", "b", "c"}, {"a", "b", "c"}, {0.9, 0.5, 0.1, 0.7, 0.6, 0.2, 0.3, 0.4, 0.4});
}

void expect_point(const OperatingPoint& pt, double threshold, double fmr, double fnmr) {
  EXPECT_EQ(pt.threshold, threshold);
  EXPECT_NEAR(pt.fmr, fmr, 1e-12) << "at threshold " << threshold;
  EXPECT_NEAR(pt.fnmr, fnmr, 1e-12) << "at threshold " << threshold;
}

TEST(EvalMetrics, RanksCountTiesAgainstTheMate) {
  const std::vector<ProbeRank> r = probe_ranks(three_by_three());
  ASSERT_EQ(r.size(), 3u);
  EXPECT_EQ(r[0].rank, 1u);
  EXPECT_EQ(r[0].genuine, 0.9);
  EXPECT_EQ(r[0].best_impostor, 0.5);
  EXPECT_EQ(r[0].best_impostor_subject, "b");
  EXPECT_EQ(r[1].rank, 2u);
  EXPECT_EQ(r[1].best_impostor_subject, "a");
  EXPECT_EQ(r[2].rank, 2u);
  EXPECT_EQ(r[2].genuine, 0.4);
  EXPECT_EQ(r[2].best_impostor, 0.4);
  EXPECT_EQ(r[2].best_impostor_subject, "b");
}

TEST(EvalMetrics, CmcAndRankOne) {
  // Ranks 1, 2, 2: CMC(1) = 1/3, CMC(2) = CMC(3) = 1; 1 of 3 gives [0.0084038, 0.9057007].
  const Identification id = identification(probe_ranks(three_by_three()), {0, 1, 2}, 3);
  EXPECT_EQ(id.probes, 3u);
  EXPECT_EQ(id.hits, 1u);
  EXPECT_DOUBLE_EQ(id.rank1, 1.0 / 3);
  ASSERT_EQ(id.cmc.size(), 3u);
  EXPECT_DOUBLE_EQ(id.cmc[0], 1.0 / 3);
  EXPECT_DOUBLE_EQ(id.cmc[1], 1.0);
  EXPECT_DOUBLE_EQ(id.cmc[2], 1.0);
  EXPECT_NEAR(id.rank1_ci.lo, 0.00840375866, 1e-9);
  EXPECT_NEAR(id.rank1_ci.hi, 0.90570067595, 1e-9);
}

TEST(EvalMetrics, EveryDetPointEerAndFnmrAtFmr) {
  // Genuine {0.9, 0.6, 0.4}; impostors {0.5, 0.1, 0.7, 0.2, 0.3, 0.4}. At threshold t:
  // FMR = #impostors >= t / 6, FNMR = #genuine < t / 3.
  const Verification v = verification(three_by_three());
  EXPECT_EQ(v.genuine, 3u);
  EXPECT_EQ(v.impostor, 6u);
  EXPECT_EQ(v.not_compared, 0u);
  ASSERT_EQ(v.curve.size(), 9u);  // 8 distinct scores + the point above the top
  expect_point(v.curve[0], 0.1, 6.0 / 6, 0);
  expect_point(v.curve[1], 0.2, 5.0 / 6, 0);
  expect_point(v.curve[2], 0.3, 4.0 / 6, 0);
  expect_point(v.curve[3], 0.4, 3.0 / 6, 0);  // 0.4 is both a genuine and an impostor score
  expect_point(v.curve[4], 0.5, 2.0 / 6, 1.0 / 3);
  expect_point(v.curve[5], 0.6, 1.0 / 6, 1.0 / 3);
  expect_point(v.curve[6], 0.7, 1.0 / 6, 2.0 / 3);
  expect_point(v.curve[7], 0.9, 0, 2.0 / 3);
  EXPECT_GT(v.curve[8].threshold, 0.9);
  EXPECT_EQ(v.curve[8].fmr, 0);
  EXPECT_EQ(v.curve[8].fnmr, 1);
  // FMR = FNMR = 1/3 at 0.5.
  EXPECT_NEAR(v.eer, 1.0 / 3, 1e-12);
  EXPECT_EQ(v.eer_threshold, 0.5);
  // Only 0.9 and above reach FMR 0: FNMR 2/3 at both targets.
  EXPECT_NEAR(v.fnmr_at_fmr_1e2, 2.0 / 3, 1e-12);
  EXPECT_NEAR(v.fnmr_at_fmr_1e3, 2.0 / 3, 1e-12);
  EXPECT_EQ(v.threshold_at_fmr_1e2, 0.9);
  EXPECT_EQ(v.threshold_at_fmr_1e3, 0.9);
}

TEST(EvalMetrics, NanRowsAndProbesWithoutMate) {
  //        a    b
  //   a1  0.8  0.2   rank 1
  //   a2  nan  nan   failure to acquire: rank 0, not compared twice
  //   b1  0.3  0.9   rank 1
  //   x1  0.4  0.6   subject x is not enrolled: rank 0, all impostors
  const ScoreMatrix m =
      matrix({"a", "a", "b", "x"}, {"a", "b"}, {0.8, 0.2, kNaN, kNaN, 0.3, 0.9, 0.4, 0.6});
  const std::vector<ProbeRank> r = probe_ranks(m);
  EXPECT_EQ(r[1].rank, 0u);
  EXPECT_TRUE(std::isnan(r[1].genuine));
  EXPECT_TRUE(std::isnan(r[1].best_impostor));
  EXPECT_EQ(r[1].best_impostor_subject, "");
  EXPECT_EQ(r[3].rank, 0u);
  EXPECT_TRUE(std::isnan(r[3].genuine));
  EXPECT_EQ(r[3].best_impostor, 0.6);
  EXPECT_EQ(r[3].best_impostor_subject, "b");

  // Both misses stay in the denominator: 2 of 4; 2/4 gives [0.0675860, 0.9324140].
  const Identification all = identification(r, {0, 1, 2, 3}, 2);
  EXPECT_EQ(all.probes, 4u);
  EXPECT_EQ(all.hits, 2u);
  EXPECT_DOUBLE_EQ(all.rank1, 0.5);
  EXPECT_EQ(all.cmc, (std::vector<double>{0.5, 0.5}));
  EXPECT_NEAR(all.rank1_ci.lo, 0.0675859865, 1e-9);
  EXPECT_NEAR(all.rank1_ci.hi, 0.9324140135, 1e-9);
  const Identification two = identification(r, {0, 2}, 2);
  EXPECT_EQ(two.cmc, (std::vector<double>{1.0, 1.0}));
  EXPECT_NEAR(two.rank1_ci.lo, std::sqrt(0.025), 1e-12);  // 2 of 2: lo^2 = alpha / 2
  EXPECT_EQ(two.rank1_ci.hi, 1.0);

  // Genuine {0.8, 0.9}, impostors {0.2, 0.3, 0.4, 0.6}: FMR reaches 0 at 0.8 with FNMR 0.
  const Verification v = verification(m);
  EXPECT_EQ(v.genuine, 2u);
  EXPECT_EQ(v.impostor, 4u);
  EXPECT_EQ(v.not_compared, 2u);
  ASSERT_EQ(v.curve.size(), 7u);
  expect_point(v.curve[3], 0.6, 0.25, 0);
  expect_point(v.curve[4], 0.8, 0, 0);
  expect_point(v.curve[5], 0.9, 0, 0.5);
  EXPECT_EQ(v.eer, 0);
  EXPECT_EQ(v.eer_threshold, 0.8);
  EXPECT_EQ(v.fnmr_at_fmr_1e3, 0);
  EXPECT_EQ(v.threshold_at_fmr_1e3, 0.8);
  // Rows b1 and x1 only: genuine {0.9}, impostors {0.3, 0.4, 0.6}.
  const Verification part = verification(m, {2, 3});
  EXPECT_EQ(part.genuine, 1u);
  EXPECT_EQ(part.impostor, 3u);
  EXPECT_EQ(part.not_compared, 0u);
}

TEST(EvalMetrics, SubjectWithTwoTemplates) {
  //        a_1  a_2  b_1
  //   pa   0.2  0.8  0.5   mate best 0.8 (second template)  -> rank 1
  //   pb   0.6  0.3  0.55  a's best 0.6 beats the mate 0.55  -> rank 2
  //   pa2  nan  0.4  0.5   a_1 not compared; mate 0.4 < b    -> rank 2
  ScoreMatrix m;
  m.probe_labels = {"pa", "pb", "pa2"};
  m.probe_subjects = {"a", "b", "a"};
  m.gallery_labels = {"a_1", "a_2", "b_1"};
  m.gallery_subjects = {"a", "a", "b"};
  m.scores = {0.2, 0.8, 0.5, 0.6, 0.3, 0.55, kNaN, 0.4, 0.5};
  const std::vector<ProbeRank> r = probe_ranks(m);
  EXPECT_EQ(r[0].rank, 1u);
  EXPECT_EQ(r[0].genuine, 0.8);
  EXPECT_EQ(r[1].rank, 2u);
  EXPECT_EQ(r[1].best_impostor, 0.6);
  EXPECT_EQ(r[1].best_impostor_subject, "a");
  EXPECT_EQ(r[2].rank, 2u);
  EXPECT_EQ(r[2].genuine, 0.4);
  // Every template of the mate is a genuine pair: {0.2, 0.8, 0.55, 0.4}; impostors
  // {0.5, 0.6, 0.3, 0.5}; the NaN is not compared.
  const Verification v = verification(m);
  EXPECT_EQ(v.genuine, 4u);
  EXPECT_EQ(v.impostor, 4u);
  EXPECT_EQ(v.not_compared, 1u);
}

TEST(EvalMetrics, OneProbe) {
  // a 0.5, b 0.7, c 0.2: rank 2; 0 of 1 hits gives [0, 0.975].
  const ScoreMatrix m = matrix({"a"}, {"a", "b", "c"}, {0.5, 0.7, 0.2});
  const std::vector<ProbeRank> r = probe_ranks(m);
  EXPECT_EQ(r[0].rank, 2u);
  const Identification id = identification(r, {0}, 3);
  EXPECT_EQ(id.cmc, (std::vector<double>{0, 1, 1}));
  EXPECT_EQ(id.rank1_ci.lo, 0);
  EXPECT_NEAR(id.rank1_ci.hi, 0.975, 1e-12);
  // Genuine {0.5}, impostors {0.2, 0.7}: at 0.5 FMR 1/2, FNMR 0; at 0.7 FMR 1/2, FNMR 1.
  // |FMR - FNMR| is 1/2 at both; the lower threshold wins the tie: EER 1/4 at 0.5.
  const Verification v = verification(m);
  ASSERT_EQ(v.curve.size(), 4u);
  EXPECT_DOUBLE_EQ(v.eer, 0.25);
  EXPECT_EQ(v.eer_threshold, 0.5);
}

TEST(EvalMetrics, AllScoresTied) {
  // Genuine {0.5}, impostor {0.5}: one distinct threshold (FMR 1, FNMR 0), then (0, 1).
  const Verification v = verification(matrix({"a"}, {"a", "b"}, {0.5, 0.5}));
  ASSERT_EQ(v.curve.size(), 2u);
  expect_point(v.curve[0], 0.5, 1, 0);
  EXPECT_DOUBLE_EQ(v.eer, 0.5);
  EXPECT_EQ(probe_ranks(matrix({"a"}, {"a", "b"}, {0.5, 0.5}))[0].rank, 2u);
}

TEST(EvalMetrics, FnmrAtFmrOverAThousandImpostors) {
  // 10 probes of subject a against a and 100 impostor subjects. Impostor scores k / 1000 for
  // k = 0..999 (probe p, impostor j: k = 100 p + j); genuine {0.5, 0.9955, 0.9985, 1 x 7}.
  ScoreMatrix m;
  m.gallery_labels.push_back("a_g");
  m.gallery_subjects.push_back("a");
  for (int j = 0; j < 100; ++j) {
    m.gallery_labels.push_back("z" + std::to_string(j) + "_g");
    m.gallery_subjects.push_back("z" + std::to_string(j));
  }
  const double genuine[10] = {0.5, 0.9955, 0.9985, 1, 1, 1, 1, 1, 1, 1};
  for (int p = 0; p < 10; ++p) {
    m.probe_labels.push_back("a_p" + std::to_string(p));
    m.probe_subjects.push_back("a");
    m.scores.push_back(genuine[p]);
    for (int j = 0; j < 100; ++j) m.scores.push_back((100 * p + j) / 1000.0);
  }
  const Verification v = verification(m);
  EXPECT_EQ(v.genuine, 10u);
  EXPECT_EQ(v.impostor, 1000u);
  // 1000 impostor values, 0.5 shared, plus 0.9955, 0.9985 and 1, plus the top end point.
  EXPECT_EQ(v.curve.size(), 1004u);
  for (std::size_t i = 1; i < v.curve.size(); ++i) {
    EXPECT_LT(v.curve[i - 1].threshold, v.curve[i].threshold);
    EXPECT_GE(v.curve[i - 1].fmr, v.curve[i].fmr);
    EXPECT_LE(v.curve[i - 1].fnmr, v.curve[i].fnmr);
  }
  // FMR <= 1 %: the lowest such threshold is 0.990 (10 impostors >= it); FNMR 1/10 (0.5).
  EXPECT_DOUBLE_EQ(v.fnmr_at_fmr_1e2, 0.1);
  EXPECT_EQ(v.threshold_at_fmr_1e2, 990 / 1000.0);
  // FMR <= 0.1 %: at the genuine score 0.9985 only 0.999 is above: FNMR 2/10 (0.5, 0.9955).
  EXPECT_DOUBLE_EQ(v.fnmr_at_fmr_1e3, 0.2);
  EXPECT_EQ(v.threshold_at_fmr_1e3, 0.9985);
  // At 0.9: FMR 100/1000 = FNMR 1/10.
  EXPECT_DOUBLE_EQ(v.eer, 0.1);
  EXPECT_EQ(v.eer_threshold, 900 / 1000.0);
}

TEST(EvalMetrics, FnmrAtFmrOnAHandCurve) {
  const std::vector<OperatingPoint> curve = {
      {1, 0.5, 0}, {2, 0.02, 0.1}, {3, 0.01, 0.3}, {4, 0.001, 0.6}, {5, 0, 1}};
  const OperatingPoint at2 = fnmr_at_fmr(curve, 0.01);
  EXPECT_EQ(at2.threshold, 3);
  EXPECT_EQ(at2.fnmr, 0.3);
  EXPECT_EQ(fnmr_at_fmr(curve, 0.001).threshold, 4);
  EXPECT_EQ(fnmr_at_fmr(curve, 1).fnmr, 0);
  const OperatingPoint none = fnmr_at_fmr({}, 0.01);  // nothing qualifies: FNMR 1
  EXPECT_EQ(none.fnmr, 1);
  EXPECT_EQ(none.fmr, 0);
  EXPECT_EQ(fnmr_at_fmr(curve, -1).fnmr, 1);
}

TEST(EvalMetrics, EmptyAndAllNanMatrices) {
  const ScoreMatrix empty;
  EXPECT_TRUE(probe_ranks(empty).empty());
  const Identification id = identification({}, {}, 10);
  EXPECT_EQ(id.probes, 0u);
  EXPECT_EQ(id.rank1, 0);
  EXPECT_EQ(id.cmc, std::vector<double>(10, 0.0));
  EXPECT_EQ(id.rank1_ci.lo, 0);
  EXPECT_EQ(id.rank1_ci.hi, 1);
  const Verification v = verification(empty);
  EXPECT_EQ(v.genuine + v.impostor + v.not_compared, 0u);
  EXPECT_TRUE(v.curve.empty());
  EXPECT_TRUE(std::isnan(v.eer));
  EXPECT_TRUE(std::isnan(v.fnmr_at_fmr_1e2));

  const ScoreMatrix nan = matrix({"a", "b"}, {"a", "b"}, {kNaN, kNaN, kNaN, kNaN});
  for (const ProbeRank& r : probe_ranks(nan)) EXPECT_EQ(r.rank, 0u);
  const Verification vn = verification(nan);
  EXPECT_EQ(vn.not_compared, 4u);
  EXPECT_TRUE(vn.curve.empty());
  EXPECT_TRUE(std::isnan(vn.eer));
  const ScoreHistograms h = score_histograms(nan, 5);
  EXPECT_EQ(h.genuine, std::vector<std::size_t>(5, 0));
  EXPECT_EQ(h.impostor, std::vector<std::size_t>(5, 0));
}

TEST(EvalMetrics, ScoreHistograms) {
  //        a    b    c
  //   pa   4    0   nan    genuine 4, impostor 0
  //   pb   1    2   inf    genuine 2, impostor 1; NaN and inf skipped
  // Range [0, 4] in 4 bins of width 1: 0 -> bin 0, 1 -> 1, 2 -> 2, the maximum 4 -> bin 3.
  const ScoreMatrix m = matrix({"a", "b"}, {"a", "b", "c"},
                               {4, 0, kNaN, 1, 2, std::numeric_limits<double>::infinity()});
  const ScoreHistograms h = score_histograms(m, 4);
  EXPECT_EQ(h.lo, 0);
  EXPECT_EQ(h.hi, 4);
  EXPECT_EQ(h.genuine, (std::vector<std::size_t>{0, 0, 1, 1}));
  EXPECT_EQ(h.impostor, (std::vector<std::size_t>{1, 1, 0, 0}));
  // A zero-width range puts everything in the last bin.
  const ScoreHistograms flat = score_histograms(matrix({"a"}, {"a", "b"}, {0.5, 0.5}), 3);
  EXPECT_EQ(flat.lo, 0.5);
  EXPECT_EQ(flat.hi, 0.5);
  EXPECT_EQ(flat.genuine, (std::vector<std::size_t>{0, 0, 1}));
  EXPECT_EQ(flat.impostor, (std::vector<std::size_t>{0, 0, 1}));
  testing::expect_error([&] { score_histograms(m, 0); }, ErrorKind::kUsage, "bins");
}

TEST(EvalMetrics, ValidateRejectsBadShapes) {
  ScoreMatrix m = three_by_three();
  m.scores.pop_back();
  testing::expect_error([&] { probe_ranks(m); }, ErrorKind::kUsage, "8 scores for 3 probes");
  m = three_by_three();
  m.gallery_labels[2] = m.gallery_labels[0];
  testing::expect_error([&] { m.validate(); }, ErrorKind::kUsage, "'a_g' appears more than once");
  m = three_by_three();
  m.probe_subjects.pop_back();
  testing::expect_error([&] { verification(m); }, ErrorKind::kUsage, "probe subjects");
  testing::expect_error([] { verification(three_by_three(), {3}); }, ErrorKind::kUsage,
                        "row 3 is out of range");
  testing::expect_error([] { identification({}, {0}); }, ErrorKind::kUsage, "out of range");
}

}  // namespace
}  // namespace mpuface::eval
