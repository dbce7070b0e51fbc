// `mpuface eval` end to end (host/eval/eval.hpp) on a tiny built-in dataset (5 subjects:
// frontal1 enrolled; frontal2, sonrisa and a profile as probes): failures to acquire counted as
// misses, the score matrix and the ranks against a brute-force reading of it, the OpenCL
// matcher's scores against its CPU oracle, the whole-face classic baseline, the report files,
// the naive peer on the raw captures, and the scale study (distractors that tie with the mates
// count against them).
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "enroll/cohort.hpp"
#include "eval/eval.hpp"
#include "eval/report.hpp"
#include "match/matcher.hpp"
#include "mpuface/error.hpp"
#include "store/gallery_load.hpp"
#include "synth/dataset.hpp"
#include "test_util.hpp"

namespace mpuface::eval {
namespace {

const std::filesystem::path& dataset() {
  static const std::filesystem::path dir = [] {
    const std::filesystem::path d = testing::process_temp_dir("mpuface_eval_");
    synth::SynthSettings s;
    s.subjects = 5;
    s.seed = 11;
    s.categories = {"frontal1", "frontal2", "sonrisa", "izquierda"};
    s.out = d / "data";
    synth::generate_dataset(s);
    return d;
  }();
  return dir;
}

EvalSettings settings(std::vector<std::string> matchers) {
  EvalSettings s;
  s.dataset = dataset() / "data";
  s.matchers = std::move(matchers);
  s.cache_dir = dataset() / "cache";
  return s;
}

const EvalReport& report() {
  static const EvalReport r = run_eval(
      settings({"adaptive", "adaptive-cpu", "kdtree", "kdtree-classic", "kdtree-centroid"}));
  return r;
}

const MatcherEval& matcher(const std::string& name) {
  for (const MatcherEval& m : report().matchers) {
    if (m.name == name) return m;
  }
  throw std::runtime_error("no matcher " + name);
}

TEST(EvalRun, CountsFailuresAndKeepsEveryProbe) {
  const EvalReport& r = report();
  EXPECT_NE(r.protocol.find("manifest role 'gallery'"), std::string::npos) << r.protocol;
  EXPECT_TRUE(r.has_seed);
  EXPECT_EQ(r.seed, 11u);
  EXPECT_EQ(r.gallery_scans, 5u);
  EXPECT_EQ(r.gallery_subjects.size() + r.failed_to_enroll.size(), 5u);
  ASSERT_EQ(r.probes.size(), 15u);
  EXPECT_EQ(r.categories, (std::vector<std::string>{"frontal2", "sonrisa", "izquierda"}));
  std::size_t failed = 0;
  for (const ProbeOutcome& p : r.probes) {
    if (!p.acquired) {
      ++failed;
      EXPECT_EQ(p.landmarks.rfind("failed: ", 0), 0u) << p.landmarks;
    }
  }
  EXPECT_EQ(failed, r.failed_to_acquire);
  EXPECT_GE(failed, 3u) << "the built-in profiles have no landmarks";
  for (const MatcherEval& m : r.matchers) {
    ASSERT_TRUE(m.error.empty()) << m.name << ": " << m.error;
    EXPECT_EQ(m.all.probes, 15u) << m.name;  // failures stay in the denominator
    EXPECT_EQ(m.categories.at("izquierda").probes, 5u);
    EXPECT_GT(m.ms_per_match, 0) << m.name;
  }
}

TEST(EvalRun, RanksReadTheScoreMatrixBruteForce) {
  const EvalReport& r = report();
  for (const MatcherEval& m : r.matchers) {
    const ScoreMatrix& s = m.scores;
    ASSERT_EQ(s.rows(), r.probes.size());
    ASSERT_EQ(s.cols(), r.gallery_subjects.size());
    std::size_t hits = 0, genuine = 0, impostor = 0;
    for (std::size_t p = 0; p < s.rows(); ++p) {
      if (!r.probes[p].acquired && m.name != "kdtree-classic" && !matcher_raw_scans(m.name)) {
        for (std::size_t g = 0; g < s.cols(); ++g) EXPECT_TRUE(std::isnan(s.at(p, g)));
      }
      if (std::isnan(s.at(p, 0))) {
        EXPECT_EQ(m.ranks[p].rank, 0u);
        continue;
      }
      double mate = -1;
      for (std::size_t g = 0; g < s.cols(); ++g) {
        if (s.gallery_subjects[g] == s.probe_subjects[p]) mate = s.at(p, g);
        ++(s.gallery_subjects[g] == s.probe_subjects[p] ? genuine : impostor);
      }
      std::size_t ahead = 0;
      for (std::size_t g = 0; g < s.cols(); ++g) {
        if (s.gallery_subjects[g] != s.probe_subjects[p] && s.at(p, g) >= mate) ++ahead;
      }
      EXPECT_EQ(m.ranks[p].rank, 1 + ahead) << m.name << " probe " << s.probe_labels[p];
      if (ahead == 0) ++hits;
    }
    EXPECT_EQ(m.all.hits, hits) << m.name;
    EXPECT_EQ(m.verify.genuine, genuine) << m.name;
    EXPECT_EQ(m.verify.impostor, impostor) << m.name;
    // Every pair once a frame: the probes matched in other frames too count each of them (the
    // matchers of whole faces and raw captures have probe sets of their own).
    std::size_t frame_pairs = 0;
    for (const ProbeOutcome& p : r.probes) frame_pairs += p.frames * s.cols();
    if (m.name == "kdtree-classic" || matcher_raw_scans(m.name)) {
      EXPECT_GE(m.pairs, genuine + impostor) << m.name;
    } else {
      EXPECT_EQ(m.pairs, frame_pairs) << m.name;
    }
  }
}

TEST(EvalRun, OpenClScoresMatchTheCpuOracle) {
  const ScoreMatrix& ocl = matcher("adaptive").scores;
  const ScoreMatrix& cpu = matcher("adaptive-cpu").scores;
  ASSERT_EQ(ocl.scores.size(), cpu.scores.size());
  for (std::size_t i = 0; i < ocl.scores.size(); ++i) {
    if (std::isnan(cpu.scores[i])) {
      EXPECT_TRUE(std::isnan(ocl.scores[i]));
    } else {
      // float SDF sampling (OpenCL) against double (CPU): good matches agree to 1e-4; a poor
      // pair's ICP path (score ~0.24, far from converged) drifted by 1.5e-3.
      EXPECT_NEAR(ocl.scores[i], cpu.scores[i], cpu.scores[i] > 0.5 ? 1e-3 : 3e-3) << "pair " << i;
    }
  }
  EXPECT_EQ(matcher("adaptive").all.hits, matcher("adaptive-cpu").all.hits);
}

TEST(EvalRun, ClassicBaselineMatchesWholeFaces) {
  // Untrimmed whole faces: a genuine pair's score is not the cropped, trimmed kd-tree's.
  const ScoreMatrix& classic = matcher("kdtree-classic").scores;
  const ScoreMatrix& kd = matcher("kdtree").scores;
  double differ = 0;
  for (std::size_t i = 0; i < kd.scores.size(); ++i) {
    if (!std::isnan(kd.scores[i]) && !std::isnan(classic.scores[i])) {
      differ = std::max(differ, std::abs(kd.scores[i] - classic.scores[i]));
    }
  }
  EXPECT_GT(differ, 1e-3);
}

TEST(EvalRun, NaivePeerMatchesTheRawCapturesOfEveryProbe) {
  // No landmarks: the profiles the others cannot acquire are matched too, and on the whole a
  // genuine pair scores above an impostor.
  const EvalReport& r = report();
  const MatcherEval& peer = matcher("kdtree-centroid");
  ASSERT_TRUE(peer.error.empty()) << peer.error;
  const ScoreMatrix& s = peer.scores;
  double genuine = 0, impostor = 0;
  std::size_t ng = 0, ni = 0;
  for (std::size_t p = 0; p < s.rows(); ++p) {
    for (std::size_t g = 0; g < s.cols(); ++g) {
      ASSERT_TRUE(std::isfinite(s.at(p, g))) << s.probe_labels[p];
      const bool mate = s.gallery_subjects[g] == s.probe_subjects[p];
      (mate ? genuine : impostor) += s.at(p, g);
      ++(mate ? ng : ni);
    }
  }
  EXPECT_EQ(peer.pairs, r.probes.size() * r.gallery_subjects.size());
  EXPECT_GT(genuine / static_cast<double>(ng), impostor / static_cast<double>(ni));
  EXPECT_GE(peer.categories.at("frontal2").hits, 3u);
  bool staged = false;
  for (const StageTime& t : r.stages) staged = staged || t.stage == "raw captures";
  EXPECT_TRUE(staged);
}

TEST(EvalRun, WritesTheReportAndItsScoreFiles) {
  const std::filesystem::path out = dataset() / "report";
  const WrittenReport w = write_report(report(), out, false);
  for (const char* f : {"report.md", "report.json", "per_probe_adaptive.csv",
                        "scores_kdtree-classic.bob4", "scores_adaptive.mtx", "scores.mask"}) {
    EXPECT_TRUE(std::filesystem::is_regular_file(out / f)) << f;
  }
  std::ifstream in(out / "report.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["seed"], 11);
  EXPECT_EQ(j["matchers"]["kdtree"]["categories"]["frontal2"]["probes"], 5);
  EXPECT_TRUE(j["matchers"]["adaptive"].contains("fnmr_at_fmr_0.001"));
}

TEST(EvalRun, DistractorsThatTieWithTheMatesCountAgainstThem) {
  // The dataset as its own distractors: every template gets an identical copy under another
  // name, so with both in the gallery no probe is first any more.
  // The naive peer's distractors are their raw captures: the same ties.
  EvalSettings s = settings({"adaptive", "kdtree-centroid"});
  s.distractors = {dataset() / "data"};
  s.gallery_sizes = {5, 10};
  const EvalReport r = run_eval(s);
  EXPECT_EQ(r.distractor_templates, r.gallery_subjects.size() / 2);
  ASSERT_EQ(r.scale.size(), 4u);
  for (const std::string name : {"adaptive", "kdtree-centroid"}) {
    const std::size_t k = name == "adaptive" ? 0 : 2;
    ASSERT_EQ(r.scale[k].matcher, name);
    EXPECT_EQ(r.scale[k].gallery_size, 5u);
    EXPECT_EQ(r.scale[k].id.hits, matcher(name).all.hits) << name;
    EXPECT_EQ(r.scale[k + 1].gallery_size, 10u);
    EXPECT_EQ(r.scale[k + 1].id.hits, 0u) << name;
    EXPECT_NEAR(r.scale[k + 1].ms_per_probe, 2 * r.scale[k].ms_per_probe, 1e-9);
  }
}

// The score normalisation in eval (EvalSettings::norm) against the gallery's own cohort as
// `mpuface gallery cohort` stores it: the same statistics, so every normalised score is the raw
// score of the plain run normalised by them. With 5 subjects the default needs more members and
// leaves the scores raw.
TEST(EvalRun, NormalisedScoresEqualTheGalleryCohortsNormalisation) {
  const MatcherEval& raw = matcher("adaptive");
  EXPECT_FALSE(raw.normalised);  // 4 impostors a template, fewer than the default's 30
  EXPECT_EQ(report().normalisation, "znorm-blend");
  EvalSettings s = settings({"adaptive"});
  s.norm.min_members = 3;
  const EvalReport r = run_eval(s);
  const MatcherEval& m = r.matchers.front();
  ASSERT_TRUE(m.normalised);
  EXPECT_EQ(m.cohort_members, r.gallery_subjects.size());

  const std::filesystem::path copy = dataset() / "cohort_copy.db";
  std::filesystem::remove(copy);
  GalleryStore::open(dataset() / "cache" / "eval_gallery.db", false).backup(copy);
  GalleryStore store = GalleryStore::open(copy, false);
  CohortSettings cs;
  cs.icp = s.icp;
  cs.norm = s.norm;
  (void)build_cohort(store, cs);
  // The same matches calibrate eval's decisions and `mpuface calibrate` (CPU and OpenCL agree to
  // ~1e-6), and eval scores them on the probes.
  const std::optional<GalleryCalibration> stored = store.calibration();
  ASSERT_TRUE(stored.has_value());
  ASSERT_TRUE(m.calibration.has_value());
  EXPECT_NEAR(m.calibration->verify_threshold, stored->verify_threshold, 1e-6);
  EXPECT_NEAR(m.calibration->identify_threshold, stored->identify_threshold, 1e-6);
  EXPECT_EQ(m.calibrated.genuine + m.calibrated.impostor, m.verify.genuine + m.verify.impostor);
  std::size_t false_matches = 0;
  for (std::size_t p = 0; p < raw.scores.rows(); ++p) {
    for (std::size_t col = 0; col < raw.scores.cols(); ++col) {
      const double v = raw.scores.at(p, col);
      if (!std::isnan(v) && raw.scores.probe_subjects[p] != raw.scores.gallery_subjects[col]) {
        false_matches += v >= m.calibration->verify_threshold ? 1 : 0;
      }
    }
  }
  EXPECT_DOUBLE_EQ(m.calibrated.verify_fmr, double(false_matches) / double(m.calibrated.impostor));
  const LoadedGallery g = load_gallery(store, false);
  ASSERT_EQ(g.norms.size(), m.scores.cols());
  std::size_t compared = 0;
  for (std::size_t col = 0; col < m.scores.cols(); ++col) {
    const std::size_t item = static_cast<std::size_t>(
        std::find(g.subjects.begin(), g.subjects.end(), m.scores.gallery_subjects[col]) -
        g.subjects.begin());
    ASSERT_LT(item, g.size());
    for (std::size_t p = 0; p < m.scores.rows(); ++p) {
      const double want =
          normalise_score(raw.scores.at(p, col), g.norms[item], g.norm_scale, s.norm);
      if (std::isnan(want)) {
        EXPECT_TRUE(std::isnan(m.scores.at(p, col)));
        continue;
      }
      EXPECT_NEAR(m.scores.at(p, col), want, 1e-6) << p << " x " << col;
      ++compared;
    }
  }
  EXPECT_GT(compared, 20u);
}

TEST(EvalRun, UsageErrors) {
  EvalSettings s = settings({"adaptive", "nope"});
  EXPECT_THROW(run_eval(s), Error);
  s.matchers = {};
  EXPECT_THROW(run_eval(s), Error);
  s.matchers = {"kdtree"};
  s.dataset = dataset() / "nowhere";
  EXPECT_THROW(run_eval(s), Error);
}

// Two of the five subjects left out of the gallery: their probes are non-mated searches, the
// closed-set figures count the other probes only, and the open set is scored from the same
// ranks (open_set.hpp) and reported.
TEST(EvalRun, NonMatedSubjectsLeaveTheGalleryAndScoreTheOpenSet) {
  EvalSettings s = settings({"adaptive-cpu"});
  s.cache_dir = dataset() / "cache_open_set";
  s.non_mated_subjects = 2;
  const EvalReport r = run_eval(s);
  ASSERT_EQ(r.non_mated_subjects.size(), 2u);
  EXPECT_NE(r.protocol.find("2 subjects left out"), std::string::npos) << r.protocol;
  EXPECT_NE(r.protocol.find(r.non_mated_subjects[0] + ", " + r.non_mated_subjects[1]),
            std::string::npos)
      << r.protocol;
  for (const std::string& left : r.non_mated_subjects) {
    EXPECT_EQ(std::count(r.gallery_subjects.begin(), r.gallery_subjects.end(), left), 0) << left;
  }
  std::vector<std::size_t> mated, non_mated;
  for (std::size_t i = 0; i < r.probes.size(); ++i) {
    const ProbeOutcome& p = r.probes[i];
    const bool left =
        std::count(r.non_mated_subjects.begin(), r.non_mated_subjects.end(), p.subject) > 0;
    EXPECT_EQ(p.non_mated, left) << p.label;
    (left ? non_mated : mated).push_back(i);
  }
  EXPECT_EQ(non_mated.size(), 6u);  // 2 subjects x 3 probe categories
  ASSERT_EQ(r.matchers.size(), 1u);
  const MatcherEval& m = r.matchers.front();
  ASSERT_TRUE(m.error.empty()) << m.error;
  EXPECT_EQ(m.all.probes, mated.size());
  const OpenSet want = open_set(m.ranks, mated, non_mated);
  EXPECT_EQ(m.open_set.mated, mated.size());
  EXPECT_EQ(m.open_set.non_mated, non_mated.size());
  ASSERT_EQ(m.open_set.points.size(), want.points.size());
  for (std::size_t k = 0; k < want.points.size(); ++k) {
    EXPECT_EQ(m.open_set.points[k].threshold, want.points[k].threshold);
    EXPECT_EQ(m.open_set.points[k].fnir, want.points[k].fnir);
  }
  const nlohmann::json j = nlohmann::json::parse(report_json(r));
  EXPECT_EQ(j["probes"]["non_mated"], 6);
  EXPECT_EQ(j["matchers"]["adaptive-cpu"]["open_set"]["non_mated"], 6);
  EXPECT_NE(report_markdown(r, {}).find("## Open-set identification"), std::string::npos);
  // Without left-out subjects there is no open set to report.
  EXPECT_TRUE(
      nlohmann::json::parse(report_json(report()))["matchers"]["adaptive"]["open_set"].is_null());

  s.non_mated_subjects = 5;  // every subject: no gallery left
  EXPECT_THROW(run_eval(s), Error);
}

}  // namespace
}  // namespace mpuface::eval
