// The report writers of `mpuface eval` (host/eval/report.hpp) on a small hand-built report:
// 2 gallery subjects, 4 probes in 2 categories (one failed to acquire), 2 matchers (one failed).
// Every figure in the report is set by hand here, so the checks test the writing alone.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "eval/report.hpp"
#include "eval/score_files.hpp"
#include "test_util.hpp"

namespace mpuface::eval {
namespace {

using nlohmann::json;
using testing::expect_error;
using testing::read_text;
using testing::temp_dir;
constexpr double kReportNaN = std::numeric_limits<double>::quiet_NaN();

// Scores (rows = probes, cols = s1_frontal1, s2_frontal1) and the ranks they give by hand:
//   s1_frontal2 [0.9, 0.2]  mate best 0.9 > 0.2        -> rank 1
//   s2_frontal2 [0.6, 0.5]  mate 0.5 < impostor 0.6    -> rank 2
//   s1_gesto    [0.7, 0.7]  a tie counts against mate  -> rank 2
//   s2_gesto    [NaN, NaN]  failure to acquire         -> rank 0 (a miss)
MatcherEval adaptive() {
  MatcherEval m;
  m.name = "adaptive";
  m.ms_per_match = 12.5;
  m.cpu_ms_per_match = 20;
  m.wall_s = 0.1;
  m.pairs = 6;
  m.scores.probe_labels = {"s1_frontal2", "s2_frontal2", "s1_gesto", "s2_gesto"};
  m.scores.probe_subjects = {"s1", "s2", "s1", "s2"};
  m.scores.gallery_labels = {"s1_frontal1", "s2_frontal1"};
  m.scores.gallery_subjects = {"s1", "s2"};
  m.scores.scores = {0.9, 0.2, 0.6, 0.5, 0.7, 0.7, kReportNaN, kReportNaN};
  m.ranks = {{1, 0.9, 0.2, "s2"},
             {2, 0.5, 0.6, "s1"},
             {2, 0.7, 0.7, "s2"},
             {0, kReportNaN, kReportNaN, ""}};
  // 1 hit of 4; Clopper-Pearson 95 %: lo = 1 - 0.975^(1/4), hi from (1-p)^4 + 4p(1-p)^3 = 0.025.
  m.all = {4, 1, 0.25, {0.0063, 0.8059}, {0.25, 0.75, 0.75}};
  m.categories["frontal2"] = {2, 1, 0.5, {0.0126, 0.9874}, {0.5, 1.0, 1.0}};
  m.categories["gesto"] = {2, 0, 0.0, {0.0, 0.8419}, {0.0, 0.5, 0.5}};
  m.verify.genuine = 3;   // 0.9, 0.5, 0.7 (the NaN row is not compared)
  m.verify.impostor = 3;  // 0.2, 0.6, 0.7
  m.verify.not_compared = 2;
  m.verify.eer = 1.0 / 3.0;
  m.verify.eer_threshold = 0.6;
  m.verify.fnmr_at_fmr_1e2 = 2.0 / 3.0;
  m.verify.fnmr_at_fmr_1e3 = 2.0 / 3.0;
  m.verify.threshold_at_fmr_1e2 = 0.9;  // above every impostor: only the 0.9 genuine passes
  m.verify.threshold_at_fmr_1e3 = 0.9;
  return m;
}

EvalReport sample() {
  EvalReport r;
  r.protocol = "gallery = frontal1 (2), probes = frontal2, gesto";
  r.dataset = "/data/tiny";
  r.dataset_name = "builtin gavabdb";
  r.seed = 42;
  r.has_seed = true;
  r.version = "0.7.0 (v0.7-3-gabc)";
  r.started_utc = "2024-05-01T12:00:00Z";
  r.device = "cpu";
  r.threads = 2;
  r.gallery_subjects = {"s1", "s2"};
  r.failed_to_enroll = {"/data/tiny/s3_frontal1.wrl: no nose tip"};
  r.gallery_scans = 3;
  r.probes = {{"s1_frontal2", "s1", "frontal2", "p0.wrl", "ok", true, true},
              {"s2_frontal2", "s2", "frontal2", "p1.wrl", "fallback", true, true},
              {"s1_gesto", "s1", "gesto", "p2.wrl", "ok", true, true},
              {"s2_gesto", "s2", "gesto", "p3.wrl", "failed: no \"nose\", tip", false, true}};
  r.failed_to_acquire = 1;
  r.categories = {"frontal2", "gesto"};
  r.matchers.push_back(adaptive());
  MatcherEval broken;
  broken.name = "embree-ray";
  broken.error = "Embree | not built";
  r.matchers.push_back(broken);
  r.stages = {{"enroll", 1.5}, {"match", 2.25}};
  r.probe_points = 1234;
  return r;
}

bool contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

TEST(EvalReport, JsonHasTheIssueKeys) {
  const json j = json::parse(report_json(sample()));
  EXPECT_EQ(j["protocol"], "gallery = frontal1 (2), probes = frontal2, gesto");
  EXPECT_EQ(j["dataset"], "/data/tiny");
  EXPECT_EQ(j["seed"], 42);
  const json& a = j["matchers"]["adaptive"];
  EXPECT_DOUBLE_EQ(a["ms_per_match"].get<double>(), 12.5);
  EXPECT_DOUBLE_EQ(a["eer"].get<double>(), 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(a["fnmr_at_fmr_0.001"].get<double>(), 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(a["fnmr_at_fmr_0.01"].get<double>(), 2.0 / 3.0);
  EXPECT_EQ(a["categories"]["frontal2"]["probes"], 2);
  EXPECT_EQ(a["categories"]["frontal2"]["hits"], 1);
  EXPECT_DOUBLE_EQ(a["categories"]["frontal2"]["rank1"].get<double>(), 0.5);  // a fraction
  EXPECT_EQ(a["categories"]["frontal2"]["label"], "neutral");
  EXPECT_EQ(a["categories"]["gesto"]["label"], "random gesture");
  EXPECT_DOUBLE_EQ(a["categories"]["gesto"]["rank1"].get<double>(), 0.0);
  EXPECT_DOUBLE_EQ(a["categories"]["gesto"]["rank1_ci"][1].get<double>(), 0.8419);
  EXPECT_EQ(a["all"]["probes"], 4);
  EXPECT_EQ(a["all"]["hits"], 1);
  EXPECT_DOUBLE_EQ(a["all"]["rank1_ci"][0].get<double>(), 0.0063);
  EXPECT_EQ(a["all"]["cmc"], json({0.25, 0.75, 0.75}));
  EXPECT_EQ(a["genuine"], 3);
  EXPECT_EQ(a["impostor"], 3);
  EXPECT_EQ(a["pairs"], 6);
  EXPECT_TRUE(a["speedup_vs_kdtree"].is_null());  // no kdtree in this run
  // The failed matcher keeps the issue's keys, as null, and says why.
  const json& e = j["matchers"]["embree-ray"];
  EXPECT_EQ(e["error"], "Embree | not built");
  EXPECT_TRUE(e["ms_per_match"].is_null());
  EXPECT_TRUE(e["eer"].is_null());
  EXPECT_TRUE(e["categories"].empty());
  // Extras: failures counted, not hidden; stages; the run's provenance.
  EXPECT_EQ(j["gallery"]["subjects"], 2);
  EXPECT_EQ(j["gallery"]["scans"], 3);
  EXPECT_EQ(j["gallery"]["failed_to_enroll"][0], "/data/tiny/s3_frontal1.wrl: no nose tip");
  EXPECT_EQ(j["probes"]["total"], 4);
  EXPECT_EQ(j["probes"]["failed_to_acquire"], 1);
  EXPECT_EQ(j["probes"]["failures"][0]["label"], "s2_gesto");
  EXPECT_EQ(j["probes"]["fallback_landmarks"], 1);
  EXPECT_EQ(j["stages"][1]["stage"], "match");
  EXPECT_DOUBLE_EQ(j["stages"][1]["seconds"].get<double>(), 2.25);
  EXPECT_EQ(j["version"], "0.7.0 (v0.7-3-gabc)");
  EXPECT_EQ(j["threads"], 2);
}

TEST(EvalReport, UnknownSeedAndTheSpeedupAgainstKdtree) {
  EvalReport r = sample();
  r.has_seed = false;
  MatcherEval kd = adaptive();
  kd.name = "kdtree";
  kd.ms_per_match = 50;
  r.matchers.push_back(kd);
  const json j = json::parse(report_json(r));
  EXPECT_TRUE(j["seed"].is_null());
  EXPECT_DOUBLE_EQ(j["matchers"]["adaptive"]["speedup_vs_kdtree"].get<double>(), 4.0);  // 50/12.5
  EXPECT_DOUBLE_EQ(j["matchers"]["kdtree"]["speedup_vs_kdtree"].get<double>(), 1.0);
  const std::string md = report_markdown(r, {});
  EXPECT_TRUE(contains(md, "| Seed | unknown |"));
  EXPECT_TRUE(contains(md, "| adaptive | 12.5 | 20 | 6 | 0.1 | 4.00× |")) << md;
  EXPECT_TRUE(contains(md, "| kdtree | 50 | 20 | 6 | 0.1 | 1.00× |")) << md;
}

TEST(EvalReport, MarkdownHasTheTablesInThePapersWords) {
  const std::string md = report_markdown(sample(), {"plots/cmc.png", "plots/roc.png"});
  // Rank-1 rows: 50.0 % of 2 with the interval in percent; the error matcher says so.
  EXPECT_TRUE(contains(md, "| neutral | 50.0 % (1/2) [1.3, 98.7] | error |")) << md;
  EXPECT_TRUE(contains(md, "| random gesture | 0.0 % (0/2) [0.0, 84.2] | error |")) << md;
  EXPECT_TRUE(contains(md, "| **all** | 25.0 % (1/4) [0.6, 80.6] | error |")) << md;
  EXPECT_LT(md.find("| neutral |"), md.find("| random gesture |"));
  // CMC: ranks 1..3 exist (the cmc has 3 entries); ranks 5 and 10 are not shown.
  EXPECT_TRUE(contains(md, "| Matcher | rank 1 | rank 2 | rank 3 |\n")) << md;
  EXPECT_TRUE(contains(md, "| adaptive | 25.0 % | 75.0 % | 75.0 % |")) << md;
  // Verification: EER 33.33 %, FNMR 66.67 % at both points, 3 genuine and 3 impostor pairs,
  // each rate with the score threshold that gives it.
  EXPECT_TRUE(
      contains(md, "| adaptive | 33.33 % (0.6000) | 66.67 % (0.9000) | 66.67 % (0.9000) | 3 | 3 |"))
      << md;
  // A '|' in the error message is escaped so that the row keeps its cells.
  EXPECT_TRUE(contains(md, "| embree-ray | error: Embree \\| not built |")) << md;
  EXPECT_TRUE(contains(md, "| adaptive | 12.5 | 20 | 6 | 0.1 |")) << md;
  EXPECT_FALSE(contains(md, "speed-up vs kdtree"));  // no kdtree here
  // Failures: FTE 1 of 3, FTA 1 of 4, each with its reason.
  EXPECT_TRUE(contains(md, "Failure to enroll: 1 of 3 gallery scans (33.3 %)")) << md;
  EXPECT_TRUE(contains(md, "/data/tiny/s3_frontal1.wrl: no nose tip"));
  EXPECT_TRUE(contains(md, "Failure to acquire: 1 of 4 probes (25.0 %)")) << md;
  EXPECT_TRUE(contains(md, "s2_gesto: failed: no \"nose\", tip"));
  EXPECT_TRUE(contains(md, "| Seed | 42 |"));
  EXPECT_TRUE(contains(md, "| **total** | 3.75 |")) << md;
  EXPECT_TRUE(contains(md, "![cmc](plots/cmc.png)"));
  EXPECT_TRUE(contains(md, "![roc](plots/roc.png)"));
  EXPECT_FALSE(contains(report_markdown(sample(), {}), "## Plots"));
}

TEST(EvalReport, Rank1TableHasFixedWidthColumns) {
  const std::string t = rank1_table(sample());
  std::vector<std::string> lines;
  std::istringstream in(t);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  ASSERT_EQ(lines.size(), 6u) << t;  // head, 2 categories, all, ms/match, the error line
  // Columns: the widest cell + 2 spaces ("random gesture" 14, "25.0 % (1/4)" 12); the last
  // column unpadded.
  EXPECT_EQ(lines[0], "probes          adaptive      embree-ray");
  EXPECT_EQ(lines[1], "neutral         50.0 % (1/2)  error");
  EXPECT_EQ(lines[2], "random gesture  0.0 % (0/2)   error");
  EXPECT_EQ(lines[3], "all             25.0 % (1/4)  error");
  EXPECT_EQ(lines[4], "ms/match        12.5          —");
  EXPECT_EQ(lines[5], "embree-ray: Embree | not built");
}

TEST(EvalReport, PerProbeCsvRowsAndQuoting) {
  const EvalReport r = sample();
  const std::string csv = per_probe_csv(r, r.matchers[0]);
  EXPECT_EQ(csv,
            "label,subject,category,landmarks,acquired,rank,genuine_score,best_impostor_score,"
            "best_impostor_subject\n"
            "s1_frontal2,s1,frontal2,ok,true,1,0.9,0.2,s2\n"
            "s2_frontal2,s2,frontal2,fallback,true,2,0.5,0.6,s1\n"
            "s1_gesto,s1,gesto,ok,true,2,0.7,0.7,s2\n"
            "s2_gesto,s2,gesto,\"failed: no \"\"nose\"\", tip\",false,,,,\n");
  // The failed matcher has no rows; ranks that do not match the probes are a broken invariant.
  const std::string none = per_probe_csv(r, r.matchers[1]);
  EXPECT_EQ(std::count(none.begin(), none.end(), '\n'), 1);
  MatcherEval short_ranks = r.matchers[0];
  short_ranks.ranks.pop_back();
  expect_error([&] { per_probe_csv(r, short_ranks); }, ErrorKind::kInternal, "3 ranks for 4");
}

TEST(EvalReport, WriteReportWritesEveryFileAndTheScoresReRead) {
  const std::filesystem::path dir = temp_dir("") / "out";  // created by write_report
  EvalReport r = sample();
  r.matchers[0].name = "Adapt/ive 2";  // sanitised to adapt_ive_2
  const WrittenReport w = write_report(r, dir, /*plots=*/false);
  EXPECT_EQ(w.dir, dir);
  EXPECT_TRUE(w.plots.empty());
  for (const char* f : {"report.json", "report.md", "per_probe_adapt_ive_2.csv",
                        "scores_adapt_ive_2.bob4", "scores_adapt_ive_2.mtx", "scores.mask"}) {
    EXPECT_TRUE(std::filesystem::is_regular_file(dir / f)) << f;
    EXPECT_NE(std::find(w.files.begin(), w.files.end(), dir / f), w.files.end()) << f;
  }
  EXPECT_EQ(w.files.size(), 6u);  // nothing for the matcher that did not run
  EXPECT_FALSE(std::filesystem::exists(dir / "per_probe_embree-ray.csv"));
  EXPECT_EQ(read_text(dir / "report.md"), report_markdown(r, {}));
  EXPECT_EQ(json::parse(read_text(dir / "report.json"))["seed"], 42);

  // bob 4-column, probe-major: claimed_id = template subject, real_id = probe subject.
  const std::vector<Bob4Row> rows = read_bob4(dir / "scores_adapt_ive_2.bob4");
  ASSERT_EQ(rows.size(), 8u);
  const double expect[] = {0.9, 0.2, 0.6, 0.5, 0.7, 0.7, kReportNaN, kReportNaN};
  const char* claimed[] = {"s1", "s2"};
  const char* real[] = {"s1", "s2", "s1", "s2"};
  const char* label[] = {"s1_frontal2", "s2_frontal2", "s1_gesto", "s2_gesto"};
  for (std::size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(rows[i].claimed_id, claimed[i % 2]) << i;
    EXPECT_EQ(rows[i].real_id, real[i / 2]) << i;
    EXPECT_EQ(rows[i].test_label, label[i / 2]) << i;
    if (std::isnan(expect[i])) {
      EXPECT_TRUE(std::isnan(rows[i].score)) << i;
    } else {
      EXPECT_NEAR(rows[i].score, expect[i], 1e-8) << i;
    }
  }
  // BEE: 4 probes (query rows) x 2 templates (target columns); genuine = 0xFF.
  const BeeMatrix mtx = read_bee(dir / "scores_adapt_ive_2.mtx");
  EXPECT_EQ(mtx.target, "gallery");
  EXPECT_EQ(mtx.query, "probes");
  ASSERT_EQ(mtx.rows, 4u);
  ASSERT_EQ(mtx.cols, 2u);
  EXPECT_FLOAT_EQ(mtx.values[2], 0.6f);
  const BeeMatrix mask = read_bee(dir / "scores.mask");
  EXPECT_EQ(mask.format, 'B');
  EXPECT_EQ(mask.bytes,
            std::vector<std::uint8_t>({0xFF, 0x7F, 0x7F, 0xFF, 0xFF, 0x7F, 0x7F, 0xFF}));
}

TEST(EvalReport, EmptyReportStillWritesTheReport) {
  const EvalReport r;  // no matchers, no probes
  EXPECT_NO_THROW(json::parse(report_json(r)));
  EXPECT_TRUE(contains(report_markdown(r, {}), "Failure to acquire: 0 of 0 probes."));
  EXPECT_EQ(rank1_table(r), "probes\nall\nms/match\n");
  const std::filesystem::path dir = temp_dir("");
  const WrittenReport w = write_report(r, dir, false);
  ASSERT_EQ(w.files.size(), 2u);  // report.json and report.md
  EXPECT_FALSE(std::filesystem::exists(dir / "scores.mask"));
}

TEST(EvalReport, TwoMatchersWithOneFileNameGetDistinctFiles) {
  EvalReport r = sample();
  r.matchers[1] = adaptive();
  r.matchers[1].name = "adaptive!";  // '!' -> '_': adaptive_
  r.matchers.push_back(adaptive());
  r.matchers.back().name = "ADAPTIVE";  // lower-cased to "adaptive": taken, so adaptive-2
  const std::filesystem::path dir = temp_dir("");
  write_report(r, dir, false);
  EXPECT_TRUE(std::filesystem::exists(dir / "scores_adaptive.bob4"));
  EXPECT_TRUE(std::filesystem::exists(dir / "scores_adaptive_.bob4"));
  EXPECT_TRUE(std::filesystem::exists(dir / "scores_adaptive-2.bob4"));
  EXPECT_FALSE(std::filesystem::exists(dir / "scores_adaptive-2.mask"));  // same layout: 1 mask
}

TEST(EvalReport, WithoutPythonThePlotsAreMissingAndTheReportSaysWhy) {
  // An interpreter that does not exist stands for a machine without python3-matplotlib.
  const char* old = std::getenv("MPUFACE_PYTHON");
  const std::string saved = old ? old : "";
  ::setenv("MPUFACE_PYTHON", "/nonexistent/python3", 1);
  const std::filesystem::path dir = temp_dir("");
  const WrittenReport w = write_report(sample(), dir, /*plots=*/true);
  if (old) {
    ::setenv("MPUFACE_PYTHON", saved.c_str(), 1);
  } else {
    ::unsetenv("MPUFACE_PYTHON");
  }
  EXPECT_TRUE(w.plots.empty());
  EXPECT_FALSE(w.plot_error.empty());
  const std::string md = read_text(dir / "report.md");
  EXPECT_TRUE(contains(md, "## Plots\n\nNot drawn: " + w.plot_error)) << md;
  EXPECT_TRUE(std::filesystem::is_regular_file(dir / "report.json"));
  EXPECT_TRUE(std::filesystem::is_regular_file(dir / "scores.mask"));
}

TEST(EvalReport, WriteErrorsNameThePath) {
  const std::filesystem::path dir = temp_dir("");
  testing::write_file(dir / "blocker", "a file, not a folder");
  expect_error([&] { write_report(sample(), dir / "blocker" / "out", false); }, ErrorKind::kIo,
               (dir / "blocker" / "out").string());
}

}  // namespace
}  // namespace mpuface::eval
