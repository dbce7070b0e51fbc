// The gallery's decision thresholds (gallery/enroll/calibrate.hpp): against a brute-force oracle
// that tries every candidate threshold on random score matrices (ties, unmatched pairs, with and
// without normalisation); stored in the gallery and read back (GalleryStore::calibration), gone
// with the cohort; and, on built-in faces, the thresholds a cohort build stores equal those of
// its members matched one by one.
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <random>
#include <set>

#include <gtest/gtest.h>

#include "enroll/calibrate.hpp"
#include "enroll/cohort.hpp"
#include "enrolled_face.hpp"
#include "match/matchers.hpp"
#include "mpuface/error.hpp"
#include "test_util.hpp"

namespace mpuface {
namespace {

using testing::enrolled_face;
using testing::temp_dir;

constexpr double kInf = std::numeric_limits<double>::infinity();

// The lowest threshold, among -inf and just above every value, that at most target x total of
// `scores` reach.
double oracle_threshold(const std::vector<double>& scores, std::size_t total, double target) {
  std::set<double> candidates{-kInf};
  for (const double s : scores) candidates.insert(std::nextafter(s, kInf));
  for (const double t : candidates) {
    std::size_t reach = 0;
    for (const double s : scores) reach += s >= t ? 1 : 0;
    if (double(reach) <= target * double(total) + 1e-9) return t;
  }
  return kInf;
}

TEST(Calibrate, ThresholdsMatchTheBruteForceOracle) {
  std::mt19937 rng(2013);
  std::uniform_int_distribution<int> grid(0, 30), skip(0, 9);
  for (const std::size_t members : {2u, 5u, 40u}) {
    for (const std::size_t per_subject : {1u, 2u}) {
      for (const bool normalised : {false, true}) {
        for (const bool per_probe : {false, true}) {
          const std::size_t items = members * per_subject;
          std::vector<std::string> member_subjects, item_subjects;
          for (std::size_t m = 0; m < members; ++m)
            member_subjects.push_back("s" + std::to_string(m));
          for (std::size_t i = 0; i < items; ++i) {
            item_subjects.push_back("s" + std::to_string(i / per_subject));
          }
          std::vector<double> raw(members * items);
          for (double& v : raw) v = skip(rng) == 0 ? std::nan("") : grid(rng) / 30.0;
          std::vector<CohortStats> norms;
          CohortScale scale;
          ScoreNormSettings norm;
          if (normalised) {
            // Each item's statistics over its column, as the cohort takes them.
            for (std::size_t i = 0; i < items; ++i) {
              std::vector<double> column;
              for (std::size_t m = 0; m < members; ++m) {
                const double x = raw[m * items + i];
                if (item_subjects[i] != member_subjects[m] && !std::isnan(x)) column.push_back(x);
              }
              norms.push_back(cohort_stats(column));
            }
            scale = {0.25, 0.1};
            norm.min_members = 2;
          }
          const CalibrationTargets targets{0.05, 0.2};
          ProbeNormSettings probe_norm;
          probe_norm.enabled = per_probe;
          const GalleryCalibration c = calibrate_thresholds(
              raw, member_subjects, item_subjects, norms, scale, norm, targets, probe_norm);
          std::vector<double> impostor, top;
          for (std::size_t m = 0; m < members; ++m) {
            std::map<std::string, double> best;  // each other subject's best score
            for (std::size_t i = 0; i < items; ++i) {
              const double s = raw[m * items + i];
              if (item_subjects[i] == member_subjects[m] || std::isnan(s)) continue;
              impostor.push_back(s);
              // Leave-one-out: the item's statistics recomputed from its column without this
              // member's score.
              double n = s;
              if (normalised) {
                std::vector<double> others;
                for (std::size_t o = 0; o < members; ++o) {
                  const double x = raw[o * items + i];
                  if (o != m && item_subjects[i] != member_subjects[o] && !std::isnan(x)) {
                    others.push_back(x);
                  }
                }
                n = normalise_score(s, cohort_stats(others), scale, norm);
              }
              if (!best.count(item_subjects[i]) || n > best[item_subjects[i]]) {
                best[item_subjects[i]] = n;
              }
            }
            // The search's decision score: its top score, centred on the next (up to 20)
            // subjects' when there are at least 5 of them and the normalisation is on.
            std::vector<double> ranked;
            for (const auto& [subject, score] : best) ranked.push_back(score);
            std::sort(ranked.rbegin(), ranked.rend());
            if (ranked.empty()) continue;
            double d = ranked[0];
            const std::size_t n = std::min<std::size_t>(ranked.size() - 1, 20);
            if (per_probe && n >= 5) {
              double sum = 0;
              for (std::size_t k = 1; k <= n; ++k) sum += ranked[k];
              d = ranked[0] + (ranked[0] - sum / double(n));
            }
            top.push_back(d);
          }
          EXPECT_EQ(c.impostor_pairs, impostor.size());
          EXPECT_EQ(c.searches, members);
          EXPECT_EQ(c.templates, items);
          EXPECT_EQ(c.verify_threshold, oracle_threshold(impostor, impostor.size(), targets.fmr))
              << members << " members, " << per_subject << " a subject, normalised " << normalised;
          EXPECT_NEAR(c.identify_threshold, oracle_threshold(top, members, targets.fpir), 1e-12)
              << members << " members, " << per_subject << " a subject, normalised " << normalised
              << ", per probe " << per_probe;
          EXPECT_EQ(c.probe_norm_weight, per_probe ? 1.0 : 0.0);
        }
      }
    }
  }
}

TEST(Calibrate, LeavingOneScoreOutEqualsTheStatisticsWithoutIt) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (const std::size_t n : {2u, 3u, 10u, 300u}) {
    std::vector<double> scores(n);
    for (double& s : scores) s = u(rng);
    const CohortStats all = cohort_stats(scores);
    for (const std::size_t k : {std::size_t{0}, n - 1}) {
      std::vector<double> rest = scores;
      rest.erase(rest.begin() + static_cast<std::ptrdiff_t>(k));
      const CohortStats want = cohort_stats(rest);
      const CohortStats got = without_score(all, scores[k]);
      EXPECT_EQ(got.members, want.members);
      EXPECT_NEAR(got.mean, want.mean, 1e-12) << n;
      EXPECT_NEAR(got.sd, want.sd, 1e-9) << n;
    }
  }
  EXPECT_EQ(without_score(cohort_stats({0.5}), 0.5).members, 0u);
}

TEST(Calibrate, AnIdentifyThresholdAppliesOnlyUnderItsNormalisation) {
  GalleryCalibration c;
  c.normalised = true;
  c.norm_weight = ScoreNormSettings{}.weight;
  c.probe_norm_weight = ProbeNormSettings{}.weight;
  c.probe_norm_others = ProbeNormSettings{}.others;
  EXPECT_TRUE(identify_calibration_applies(c, ScoreNormSettings{}));
  ScoreNormSettings raw;
  raw.enabled = false;
  EXPECT_FALSE(identify_calibration_applies(c, raw));
  ScoreNormSettings other;
  other.weight = 0.75;
  EXPECT_FALSE(identify_calibration_applies(c, other));
  c.normalised = false;
  EXPECT_TRUE(identify_calibration_applies(c, raw, ProbeNormSettings{}));
  // Measured on the per-probe normalised decision score (weight 1 over 20 others): not under
  // another weight, another count, or with it off; a calibration from before it (weight 0)
  // applies only with it off.
  c.probe_norm_weight = 1.0;
  c.probe_norm_others = 20;
  EXPECT_TRUE(identify_calibration_applies(c, raw, ProbeNormSettings{}));
  ProbeNormSettings off;
  off.enabled = false;
  EXPECT_FALSE(identify_calibration_applies(c, raw, off));
  ProbeNormSettings fewer;
  fewer.others = 10;
  EXPECT_FALSE(identify_calibration_applies(c, raw, fewer));
  c.probe_norm_weight = 0;
  c.probe_norm_others = 0;
  EXPECT_FALSE(identify_calibration_applies(c, raw, ProbeNormSettings{}));
  EXPECT_TRUE(identify_calibration_applies(c, raw, off));
}

TEST(Calibrate, SizesAndTargetsAreChecked) {
  const std::vector<std::string> two{"a", "b"};
  EXPECT_THROW(calibrate_thresholds({0.1, 0.2, 0.3}, two, two, {}, {}, {}, {}), Error);
  EXPECT_THROW(calibrate_thresholds({0.1, 0.2, 0.3, 0.4}, two, two, {{0, 1, 1}}, {}, {}, {}),
               Error);
  EXPECT_THROW(calibrate_thresholds({0.1, 0.2, 0.3, 0.4}, two, two, {}, {}, {}, {0.0, 0.01}),
               Error);
  EXPECT_THROW(calibrate_thresholds({0.1, 0.2, 0.3, 0.4}, two, two, {}, {}, {}, {0.01, 1.0}),
               Error);
}

TEST(Calibrate, StoredAndReadBackAndGoneWithTheCohort) {
  GalleryStore store = GalleryStore::open(temp_dir("calibrate_store") / "g.db", true);
  EXPECT_FALSE(store.calibration().has_value());
  GalleryCalibration c;
  c.verify_threshold = 0.5791234567891234;
  c.identify_threshold = -kInf;  // every score names a mate
  c.target_fmr = 0.001;
  c.target_fpir = 0.01;
  c.impostor_pairs = 3660;
  c.searches = 61;
  c.templates = 61;
  c.matcher = "adaptive";
  c.probe_norm_weight = 1.0;
  c.probe_norm_others = 20;
  store.set_calibration(c);
  const std::optional<GalleryCalibration> back = store.calibration();
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(back->verify_threshold, c.verify_threshold);
  EXPECT_EQ(back->identify_threshold, -kInf);
  EXPECT_EQ(back->target_fmr, c.target_fmr);
  EXPECT_EQ(back->target_fpir, c.target_fpir);
  EXPECT_EQ(back->impostor_pairs, 3660u);
  EXPECT_EQ(back->searches, 61u);
  EXPECT_EQ(back->templates, 61u);
  EXPECT_EQ(back->matcher, "adaptive");
  EXPECT_EQ(back->probe_norm_weight, 1.0);
  EXPECT_EQ(back->probe_norm_others, 20u);
  store.clear_cohort();
  EXPECT_FALSE(store.calibration().has_value());
}

TEST(Calibrate, ACohortBuildStoresTheThresholdsOfItsMatches) {
  GalleryStore store = GalleryStore::open(temp_dir("calibrate_cohort") / "g.db", true);
  for (int s = 1; s <= 3; ++s) {
    const EnrollResult& r = enrolled_face(5, s, "frontal1");
    store.enroll("cara" + std::to_string(s), r.tmpl, r.registered, r.quality);
  }
  CohortSettings settings;
  settings.matcher = "adaptive-cpu";
  settings.norm.min_members = 2;
  settings.targets = {0.2, 0.4};
  const CohortBuild b = build_cohort(store, settings);
  const std::optional<GalleryCalibration> c = store.calibration();
  ASSERT_TRUE(c.has_value());
  EXPECT_EQ(c->matcher, "adaptive-cpu");
  EXPECT_EQ(c->impostor_pairs, 6u);
  EXPECT_EQ(c->searches, 3u);
  EXPECT_EQ(c->templates, 3u);
  EXPECT_EQ(c->verify_threshold, b.calibration.verify_threshold);
  // The oracle: each member against each other subject's template, one match at a time.
  const std::vector<GalleryStore::Loaded> loaded = store.load_templates();
  const std::vector<CohortMember> members = store.load_cohort();
  std::unique_ptr<Matcher> m = make_matcher("adaptive-cpu");
  std::vector<GalleryItem> items;
  for (const GalleryStore::Loaded& l : loaded) items.push_back({&l.tmpl, nullptr});
  m->prepare(items);
  std::vector<double> impostor;
  for (const CohortMember& member : members) {
    for (std::size_t t = 0; t < loaded.size(); ++t) {
      if (member.subject == loaded[t].row.subject) continue;
      impostor.push_back(
          m->match(member.probe, t, Eigen::Isometry3d::Identity(), settings.icp).score);
    }
  }
  EXPECT_EQ(c->verify_threshold, oracle_threshold(impostor, impostor.size(), 0.2));
  EXPECT_TRUE(c->normalised);
  EXPECT_EQ(c->norm_weight, settings.norm.weight);
  // identify: each member's best other-subject template, normalised with that template's
  // statistics without the member's own score (three members: one impostor left, fewer than
  // min_members = 2, so the raw score stands).
  std::vector<double> top;
  std::size_t k = 0;
  for (const CohortMember& member : members) {
    double best = -kInf;
    for (std::size_t t = 0; t < loaded.size(); ++t) {
      if (member.subject == loaded[t].row.subject) continue;
      best = std::max(best, impostor[k++]);
    }
    top.push_back(best);
  }
  EXPECT_EQ(c->identify_threshold, oracle_threshold(top, members.size(), 0.4));
  // One impostor pair of six may pass at FMR 0.2: the threshold lies above the second highest.
  std::sort(impostor.begin(), impostor.end(), std::greater<>());
  EXPECT_GT(c->verify_threshold, impostor[1]);
  EXPECT_LE(c->verify_threshold, impostor[0]);
}

}  // namespace
}  // namespace mpuface
