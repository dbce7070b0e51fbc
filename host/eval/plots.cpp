// Plots of an evaluation: the curves as JSON, and matplotlib run on them through the
// embedded host/eval/plot_eval.py. Drawing is left to a well-kept plotting library
// (python3-matplotlib, a Debian package) rather than done by hand; without it the report is
// still written and says what to install.
#include "eval/plots.hpp"

#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <utility>

#include <nlohmann/json.hpp>

#include "mpuface/error.hpp"

namespace mpuface::eval_embedded {
extern const std::pair<std::string_view, std::string_view> kFiles[];
extern const int kFileCount;
}  // namespace mpuface::eval_embedded

namespace mpuface::eval {

namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;  // keeps the report's matcher order (and so the colours)

// Curve decimation: at most about kMaxCurvePoints ROC/DET points per matcher. The EER region is
// kept whole (kEerWindow points either side), the rest thinned on log-odds axes, which stretch
// both ends the way the log ROC axis and the probit DET axes do.
constexpr std::size_t kMaxCurvePoints = 2000;
constexpr std::size_t kEerWindow = 100;

Json number(double v) {
  return std::isfinite(v) ? Json(v) : Json(nullptr);
}

// log(p / (1 - p)) bucket of a share; 0 and 1 (infinite log-odds) get buckets of their own.
long long odds_bucket(double p, double step) {
  if (!(p > 0)) return std::numeric_limits<long long>::min();
  if (!(p < 1)) return std::numeric_limits<long long>::max();
  return static_cast<long long>(std::floor(std::log(p / (1 - p)) / step));
}

double odds_span(const std::vector<OperatingPoint>& curve, double OperatingPoint::*share) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const auto& pt : curve) {
    const double p = pt.*share;
    if (p > 0 && p < 1) {
      const double t = std::log(p / (1 - p));
      lo = std::min(lo, t), hi = std::max(hi, t);
    }
  }
  return hi > lo ? hi - lo : 0.0;
}

// Indices of the curve points to keep, ascending: both ends, the EER window, and a point
// whenever FMR or FNMR enters a new log-odds bucket of width `step`.
std::vector<std::size_t> thin(const std::vector<OperatingPoint>& curve, std::size_t eer,
                              double step) {
  const std::size_t n = curve.size();
  std::vector<char> keep(n, 0);
  keep[0] = keep[n - 1] = 1;
  for (std::size_t i = eer > kEerWindow ? eer - kEerWindow : 0;
       i <= std::min(n - 1, eer + kEerWindow); ++i)
    keep[i] = 1;
  std::pair<long long, long long> last = {odds_bucket(curve[0].fmr, step),
                                          odds_bucket(curve[0].fnmr, step)};
  for (std::size_t i = 1; i < n; ++i) {
    const std::pair<long long, long long> b = {odds_bucket(curve[i].fmr, step),
                                               odds_bucket(curve[i].fnmr, step)};
    if (b != last) keep[i] = 1, last = b;
  }
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < n; ++i) {
    if (keep[i]) out.push_back(i);
  }
  return out;
}

// The curve is monotone in both shares, so a step of (both log-odds spans) / budget visits at
// most about `budget` buckets and fits kMaxCurvePoints. Where points are sparser than buckets
// (the tails) fewer are kept, so the step is then refined while the result still fits.
std::vector<std::size_t> decimate(const std::vector<OperatingPoint>& curve) {
  const std::size_t n = curve.size();
  if (n <= kMaxCurvePoints) {
    std::vector<std::size_t> all(n);
    for (std::size_t i = 0; i < n; ++i) all[i] = i;
    return all;
  }
  std::size_t eer = 0;
  for (std::size_t i = 1; i < n; ++i) {
    if (std::abs(curve[i].fmr - curve[i].fnmr) < std::abs(curve[eer].fmr - curve[eer].fnmr))
      eer = i;
  }
  const std::size_t budget = kMaxCurvePoints - (2 * kEerWindow + 1) - 8;
  const double span =
      odds_span(curve, &OperatingPoint::fmr) + odds_span(curve, &OperatingPoint::fnmr);
  double step = span > 0 ? span / static_cast<double>(budget) : 1.0;
  std::vector<std::size_t> best = thin(curve, eer, step);
  for (int refine = 0; refine < 6 && best.size() < kMaxCurvePoints * 3 / 4; ++refine) {
    step *= 0.7;
    auto finer = thin(curve, eer, step);
    if (finer.size() > kMaxCurvePoints) break;
    best = std::move(finer);
  }
  return best;
}

Json matcher_curves(const MatcherEval& m) {
  Json fmr = Json::array(), fnmr = Json::array();
  for (std::size_t i : decimate(m.verify.curve)) {
    fmr.push_back(number(m.verify.curve[i].fmr));
    fnmr.push_back(number(m.verify.curve[i].fnmr));
  }
  Json cmc = Json::array();
  for (double v : m.all.cmc) cmc.push_back(number(v));
  return Json{{"cmc", cmc},
              {"rank1", number(m.all.rank1)},
              {"roc", {{"fmr", fmr}, {"fnmr", fnmr}}},
              {"eer", number(m.verify.eer)},
              {"eer_threshold", number(m.verify.eer_threshold)},
              {"hist",
               {{"lo", number(m.histograms.lo)},
                {"hi", number(m.histograms.hi)},
                {"genuine", m.histograms.genuine},
                {"impostor", m.histograms.impostor}}}};
}

void write_text(const fs::path& path, std::string_view text) {
  std::ofstream out(path, std::ios::binary);
  out.write(text.data(), static_cast<std::streamsize>(text.size()));
  out.close();
  if (!out) throw Error(ErrorKind::kIo, path.string() + ": cannot be written");
}

// The interpreter: $MPUFACE_PYTHON, else Debian's /usr/bin/python3 (the PATH python3 may be a
// pyenv or venv one without matplotlib).
std::string interpreter() {
  const char* env = std::getenv("MPUFACE_PYTHON");
  return env && *env ? env : "/usr/bin/python3";
}

// One POSIX shell word: 'text', with each ' written as '\''.
std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

struct Run {
  int status = -1;  // exit status; -1 when it could not be started or was killed
  std::string output;
};

Run run_command(const std::string& command) {
  Run r;
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (!pipe) return r;
  char buf[4096];
  for (std::size_t got; (got = std::fread(buf, 1, sizeof buf, pipe)) > 0;)
    r.output.append(buf, got);
  const int status = pclose(pipe);
  if (status != -1 && WIFEXITED(status)) r.status = WEXITSTATUS(status);
  return r;
}

std::string tail(const std::string& text, std::size_t max_chars = 600) {
  std::string t = text;
  while (!t.empty() && (t.back() == '\n' || t.back() == ' ')) t.pop_back();
  return t.size() > max_chars ? "..." + t.substr(t.size() - max_chars) : t;
}

// Writes the JSON and the script into dir/plots/, runs the script and collects the PNGs it
// names (one a line on stdout; other lines, e.g. warnings, are ignored).
PlotResult run_plot_script(const fs::path& dir, const std::string& json_name,
                           const std::string& json, const std::vector<std::string>& flags) {
  const fs::path plots = dir / "plots";
  std::error_code ec;
  fs::create_directories(plots, ec);
  if (ec) throw Error(ErrorKind::kIo, plots.string() + ": cannot be created: " + ec.message());
  write_text(plots / json_name, json);
  write_text(plots / "plot_eval.py", plot_script());

  PlotResult result;
  const std::string python = interpreter();
  if (run_command(shell_quote(python) + " -c 'import matplotlib'").status != 0) {
    result.error = "plots skipped: " + python +
                   " with matplotlib not found (apt-get install python3-matplotlib)";
    return result;
  }
  std::string command = shell_quote(python) + " " + shell_quote((plots / "plot_eval.py").string());
  for (const auto& f : flags) command += " " + f;
  command += " " + shell_quote((plots / json_name).string());
  const Run run = run_command(command);
  std::istringstream lines(run.output);
  for (std::string line; std::getline(lines, line);) {
    if (line.size() < 4 || line.compare(line.size() - 4, 4, ".png") != 0) continue;
    const std::string name = fs::path(line).filename().string();
    if (fs::is_regular_file(plots / name)) result.files.push_back("plots/" + name);
  }
  if (run.status != 0) {
    result.error = "plots failed: " + python + " " + (plots / "plot_eval.py").string() + " " +
                   json_name + " exited with status " + std::to_string(run.status) + ": " +
                   tail(run.output);
  }
  return result;
}

}  // namespace

std::string_view plot_script() {
  for (int i = 0; i < eval_embedded::kFileCount; ++i) {
    if (eval_embedded::kFiles[i].first == "plot_eval.py") return eval_embedded::kFiles[i].second;
  }
  throw Error(ErrorKind::kInternal, "plot_eval.py is not embedded in this build");
}

// Matchers that could not run (MatcherEval::error) have no figures and are left out. Beyond the
// header's keys each matcher carries "rank1" and "eer_threshold" (the histograms' EER line).
std::string curves_json(const EvalReport& report) {
  std::string title = report.dataset_name;
  if (title.empty()) title = fs::path(report.dataset).filename().string();
  Json matchers = Json::object();
  for (const auto& m : report.matchers) {
    if (m.error.empty()) matchers[m.name] = matcher_curves(m);
  }
  return Json{{"title", title}, {"matchers", matchers}}.dump(1) + "\n";
}

PlotResult draw_eval_plots(const EvalReport& report, const fs::path& dir) {
  const bool any = std::any_of(report.matchers.begin(), report.matchers.end(),
                               [](const MatcherEval& m) { return m.error.empty(); });
  if (!any) return PlotResult{{}, "plots skipped: no matcher has figures to plot"};
  return run_plot_script(dir, "curves.json", curves_json(report), {});
}

// scale.json: "sizes" is the sorted union of the series' gallery sizes; a series without a
// point at some size has null there. rank1 as a fraction, ms_per_probe in milliseconds.
PlotResult draw_scale_plot(const std::vector<ScaleSeries>& series, const fs::path& dir) {
  std::set<std::size_t> sizes;
  for (const auto& s : series) {
    for (const auto& p : s.points) sizes.insert(p.gallery_size);
  }
  if (sizes.empty()) return PlotResult{{}, "plots skipped: no scale points to plot"};
  Json matchers = Json::object();
  for (const auto& s : series) {
    Json rank1 = Json::array(), ms = Json::array();
    for (std::size_t n : sizes) {
      const auto it = std::find_if(s.points.begin(), s.points.end(),
                                   [n](const ScalePoint& p) { return p.gallery_size == n; });
      rank1.push_back(it == s.points.end() ? Json(nullptr) : number(it->rank1));
      ms.push_back(it == s.points.end() ? Json(nullptr) : number(it->ms_per_probe));
    }
    matchers[s.matcher] = Json{{"rank1", rank1}, {"ms_per_probe", ms}};
  }
  const Json doc = {{"sizes", Json(std::vector<std::size_t>(sizes.begin(), sizes.end()))},
                    {"matchers", matchers}};
  return run_plot_script(dir, "scale.json", doc.dump(1) + "\n", {"--scale"});
}

}  // namespace mpuface::eval
