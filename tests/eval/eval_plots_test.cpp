// Evaluation plots (host/eval/plots.hpp): the curves JSON on a hand-built report, the embedded
// plot_eval.py, and matplotlib run on it (skipped where /usr/bin/python3 lacks matplotlib).
#include <sys/stat.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "eval/plots.hpp"
#include "test_util.hpp"

namespace mpuface::eval {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::read_text;

// Sets (or clears, for nullptr) MPUFACE_PYTHON for one test and restores it after.
struct PythonEnv {
  explicit PythonEnv(const char* value) {
    if (const char* old = std::getenv("MPUFACE_PYTHON")) saved = old, had = true;
    if (value)
      setenv("MPUFACE_PYTHON", value, 1);
    else
      unsetenv("MPUFACE_PYTHON");
  }
  ~PythonEnv() {
    if (had)
      setenv("MPUFACE_PYTHON", saved.c_str(), 1);
    else
      unsetenv("MPUFACE_PYTHON");
  }
  std::string saved;
  bool had = false;
};

bool has_matplotlib() {
  return std::system("/usr/bin/python3 -c 'import matplotlib' >/dev/null 2>&1") == 0;
}

// One matcher's figures, small enough to check by hand: 3 probes, CMC 1/3, 2/3, 3/3; a curve
// of 4 thresholds; 3-bin histograms.
MatcherEval small_matcher(const std::string& name) {
  MatcherEval m;
  m.name = name;
  m.all.probes = 3, m.all.hits = 1, m.all.rank1 = 1.0 / 3;
  m.all.cmc = {1.0 / 3, 2.0 / 3, 1.0};
  m.verify.curve = {{0.1, 1.0, 0.0}, {0.4, 0.5, 0.0}, {0.6, 0.25, 1.0 / 3}, {0.9, 0.0, 1.0}};
  m.verify.eer = (0.25 + 1.0 / 3) / 2;
  m.verify.eer_threshold = 0.6;
  m.histograms.lo = 0.1, m.histograms.hi = 0.9;
  m.histograms.genuine = {0, 1, 2};
  m.histograms.impostor = {4, 2, 0};
  return m;
}

EvalReport small_report() {
  EvalReport r;
  r.dataset = "/data/synth61";
  r.dataset_name = "builtin, gavabdb preset";
  r.matchers.push_back(small_matcher("adaptive"));
  MatcherEval broken;
  broken.name = "embree-ray";
  broken.error = "no embree device";
  r.matchers.push_back(broken);
  r.matchers.push_back(small_matcher("kd tree/x"));  // a name that is not a file name
  r.matchers.back().verify.eer = std::nan("");       // not computable: null in the JSON
  return r;
}

TEST(EvalPlots, CurvesJsonHoldsTheReportsFigures) {
  const json doc = json::parse(curves_json(small_report()));
  EXPECT_EQ(doc["title"], "builtin, gavabdb preset");
  ASSERT_EQ(doc["matchers"].size(), 2u);  // the matcher that could not run is left out
  EXPECT_FALSE(doc["matchers"].contains("embree-ray"));
  const json& a = doc["matchers"]["adaptive"];
  ASSERT_EQ(a["cmc"].size(), 3u);
  EXPECT_DOUBLE_EQ(a["cmc"][0].get<double>(), 1.0 / 3);
  EXPECT_DOUBLE_EQ(a["cmc"][2].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(a["rank1"].get<double>(), 1.0 / 3);
  // A curve this short is kept whole, in threshold order.
  EXPECT_EQ(a["roc"]["fmr"], json::parse("[1.0, 0.5, 0.25, 0.0]"));
  EXPECT_EQ(a["roc"]["fnmr"].size(), 4u);
  EXPECT_DOUBLE_EQ(a["roc"]["fnmr"][2].get<double>(), 1.0 / 3);
  EXPECT_DOUBLE_EQ(a["roc"]["fnmr"][3].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(a["eer"].get<double>(), 7.0 / 24);  // (1/4 + 1/3) / 2
  EXPECT_DOUBLE_EQ(a["eer_threshold"].get<double>(), 0.6);
  EXPECT_DOUBLE_EQ(a["hist"]["lo"].get<double>(), 0.1);
  EXPECT_DOUBLE_EQ(a["hist"]["hi"].get<double>(), 0.9);
  EXPECT_EQ(a["hist"]["genuine"], json::parse("[0, 1, 2]"));
  EXPECT_EQ(a["hist"]["impostor"], json::parse("[4, 2, 0]"));
  EXPECT_TRUE(doc["matchers"]["kd tree/x"]["eer"].is_null());
}

TEST(EvalPlots, CurvesJsonOfAnEmptyReport) {
  EvalReport r;
  r.dataset = "/data/gavab/";
  r.dataset += "GavabDB";
  const json doc = json::parse(curves_json(r));
  EXPECT_EQ(doc["title"], "GavabDB");  // no dataset name: the folder's
  EXPECT_TRUE(doc["matchers"].is_object());
  EXPECT_TRUE(doc["matchers"].empty());
  const PlotResult res = draw_eval_plots(r, mpuface::testing::temp_dir(""));
  EXPECT_TRUE(res.files.empty());
  EXPECT_NE(res.error.find("no matcher"), std::string::npos) << res.error;
}

// 100,001 thresholds, FMR = 1 - i/N and FNMR = i/N: the EER point is i = N/2 (0.5, 0.5).
TEST(EvalPlots, LongCurvesAreDecimatedKeepingEndsEerAndTails) {
  constexpr int kN = 100000;
  EvalReport r;
  r.matchers.push_back(small_matcher("m"));
  auto& curve = r.matchers[0].verify.curve;
  curve.clear();
  for (int i = 0; i <= kN; ++i) curve.push_back({double(i), 1.0 - double(i) / kN, double(i) / kN});
  const json doc = json::parse(curves_json(r));
  const auto fmr = doc["matchers"]["m"]["roc"]["fmr"].get<std::vector<double>>();
  const auto fnmr = doc["matchers"]["m"]["roc"]["fnmr"].get<std::vector<double>>();
  ASSERT_EQ(fmr.size(), fnmr.size());
  EXPECT_LE(fmr.size(), 2000u);
  EXPECT_GE(fmr.size(), 1000u);  // thinned, not gutted
  EXPECT_EQ(fmr.front(), 1.0);
  EXPECT_EQ(fnmr.front(), 0.0);
  EXPECT_EQ(fmr.back(), 0.0);
  EXPECT_EQ(fnmr.back(), 1.0);
  std::size_t eer = fmr.size(), low_fmr = 0, low_fnmr = 0;
  for (std::size_t i = 0; i < fmr.size(); ++i) {
    if (i > 0) {
      EXPECT_LT(fmr[i], fmr[i - 1]) << i;  // order kept, no repeats
    }
    if (fmr[i] == 0.5) eer = i;
    if (fmr[i] > 0 && fmr[i] < 1e-3) ++low_fmr;
    if (fnmr[i] > 0 && fnmr[i] < 1e-3) ++low_fnmr;
  }
  // The EER point and its 100 neighbours either side survive, contiguous (steps of 1/N).
  ASSERT_LT(eer, fmr.size());
  ASSERT_GE(eer, 100u);
  ASSERT_LT(eer + 100, fmr.size());
  EXPECT_NEAR(fmr[eer - 100], 0.5 + 100.0 / kN, 1e-12);
  EXPECT_NEAR(fmr[eer + 100], 0.5 - 100.0 / kN, 1e-12);
  // The tails the log ROC axis and the probit DET axes stretch keep detail: of the 99 points
  // with FMR in (0, 0.1 %), uniform thinning to 2,000 would keep about 2.
  EXPECT_GE(low_fmr, 50u);
  EXPECT_GE(low_fnmr, 50u);
}

TEST(EvalPlots, EmbeddedScriptEqualsTheSourceFile) {
  const fs::path source = fs::path(MPUFACE_SOURCE_DIR) / "host/eval/plot_eval.py";
  ASSERT_TRUE(fs::exists(source)) << source;
  EXPECT_EQ(std::string(plot_script()), read_text(source));
}

TEST(EvalPlots, MissingInterpreterIsAnErrorNotAThrow) {
  PythonEnv env("/nonexistent");
  const fs::path dir = mpuface::testing::temp_dir("");
  PlotResult res;
  EXPECT_NO_THROW(res = draw_eval_plots(small_report(), dir));
  EXPECT_TRUE(res.files.empty());
  EXPECT_EQ(res.error,
            "plots skipped: /nonexistent with matplotlib not found "
            "(apt-get install python3-matplotlib)");
  // The data and the script are there to re-plot by hand once matplotlib is installed.
  EXPECT_TRUE(fs::exists(dir / "plots/curves.json"));
  EXPECT_EQ(read_text(dir / "plots/plot_eval.py"), std::string(plot_script()));
}

TEST(EvalPlots, ScaleJsonAlignsTheSeriesOnTheUnionOfSizes) {
  PythonEnv env("/nonexistent");  // the JSON is written before the interpreter is looked for
  const fs::path dir = mpuface::testing::temp_dir("");
  const std::vector<ScaleSeries> series = {
      {"adaptive", {{61, 0.95, 12.5}, {1000, 0.9, 150}, {10000, 0.85, 1400}}},
      {"kdtree", {{1000, 0.8, 900}, {61, 0.9, 60}}}};
  const PlotResult res = draw_scale_plot(series, dir);
  EXPECT_NE(res.error.find("plots skipped"), std::string::npos);
  const json doc = json::parse(read_text(dir / "plots/scale.json"));
  EXPECT_EQ(doc["sizes"], json::parse("[61, 1000, 10000]"));
  EXPECT_EQ(doc["matchers"]["adaptive"]["rank1"], json::parse("[0.95, 0.9, 0.85]"));
  EXPECT_EQ(doc["matchers"]["adaptive"]["ms_per_probe"], json::parse("[12.5, 150, 1400]"));
  EXPECT_EQ(doc["matchers"]["kdtree"]["rank1"], json::parse("[0.9, 0.8, null]"));
  EXPECT_EQ(doc["matchers"]["kdtree"]["ms_per_probe"], json::parse("[60, 900, null]"));
  EXPECT_NE(draw_scale_plot({}, dir).error.find("no scale points"), std::string::npos);
}

// An interpreter that imports matplotlib but fails on the script: its status and its stderr
// reach the error string.
TEST(EvalPlots, FailingScriptRunIsReported) {
  const fs::path dir = mpuface::testing::temp_dir("");
  const fs::path fake = dir / "fake python";
  mpuface::testing::write_file(fake,
                               "#!/bin/sh\n[ \"$1\" = -c ] && exit 0\necho boom >&2\nexit 3\n");
  ::chmod(fake.c_str(), 0755);
  PythonEnv env(fake.c_str());
  const PlotResult res = draw_eval_plots(small_report(), dir);
  EXPECT_TRUE(res.files.empty());
  EXPECT_NE(res.error.find("exited with status 3: boom"), std::string::npos) << res.error;
}

void expect_png(const fs::path& path) {
  ASSERT_TRUE(fs::is_regular_file(path)) << path;
  EXPECT_GT(fs::file_size(path), 1024u) << path;
  EXPECT_EQ(read_text(path).substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8)) << path;
}

TEST(EvalPlots, DrawsEveryPlotWithMatplotlib) {
  PythonEnv env(nullptr);
  if (!has_matplotlib()) GTEST_SKIP() << "/usr/bin/python3 with matplotlib not found";
  const fs::path dir = mpuface::testing::temp_dir("");
  const PlotResult res = draw_eval_plots(small_report(), dir);
  ASSERT_EQ(res.error, "");
  const std::vector<std::string> expected = {"plots/cmc.png", "plots/roc.png", "plots/det.png",
                                             "plots/hist_adaptive.png", "plots/hist_kd_tree_x.png"};
  EXPECT_EQ(res.files, expected);
  for (const auto& f : expected) expect_png(dir / f);

  const PlotResult scale =
      draw_scale_plot({{"adaptive", {{61, 0.95, 12.5}, {1000, 0.9, 150}}}}, dir);
  ASSERT_EQ(scale.error, "");
  EXPECT_EQ(scale.files, std::vector<std::string>{"plots/scale.png"});
  expect_png(dir / "plots/scale.png");
}

// The script on malformed input: a non-zero exit and a message naming the file and the fault.
TEST(EvalPlots, ScriptRejectsMalformedInput) {
  if (!has_matplotlib()) GTEST_SKIP() << "/usr/bin/python3 with matplotlib not found";
  const fs::path dir = mpuface::testing::temp_dir("");
  mpuface::testing::write_file(dir / "plot_eval.py", std::string(plot_script()));
  const auto run = [&](const std::string& name, const std::string& body, const std::string& flag) {
    mpuface::testing::write_file(dir / name, body);
    const std::string cmd = "/usr/bin/python3 '" + (dir / "plot_eval.py").string() + "' " + flag +
                            " '" + (dir / name).string() + "' 2>&1";
    FILE* pipe = popen(cmd.c_str(), "r");
    std::string out;
    char buf[512];
    for (std::size_t got; (got = std::fread(buf, 1, sizeof buf, pipe)) > 0;) out.append(buf, got);
    const int status = pclose(pipe);
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 2) << name << ": " << out;
    return out;
  };
  EXPECT_NE(run("a.json", "{not json", "").find("a.json: is not valid JSON"), std::string::npos);
  EXPECT_NE(run("b.json", "{\"matchers\": {}}", "").find("nothing to plot"), std::string::npos);
  EXPECT_NE(run("c.json", "{\"matchers\": {\"m\": {\"cmc\": []}}}", "").find("has no 'roc'"),
            std::string::npos);
  EXPECT_NE(
      run("d.json", "{\"sizes\": [61], \"matchers\": {\"m\": {\"rank1\": [0.5, 1]}}}", "--scale")
          .find("has no 'ms_per_probe'"),
      std::string::npos);
  EXPECT_FALSE(fs::exists(dir / "cmc.png"));
}

}  // namespace
}  // namespace mpuface::eval
