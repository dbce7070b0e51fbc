// Plots of an evaluation: CMC, ROC, DET (probit axes) and genuine/impostor score
// histograms per matcher, drawn by matplotlib (python3-matplotlib, a Debian package) from a
// JSON dump of the curves. The plotting script (host/eval/plot_eval.py) is embedded in the
// binary at build time and written next to its data, so a report can be re-plotted by hand.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "eval/eval.hpp"

namespace mpuface::eval {

// The curves as JSON (plots/curves.json): {"title", "matchers": {NAME: {"cmc": [...],
// "roc": {"fmr": [...], "fnmr": [...]}, "eer", "hist": {"lo", "hi", "genuine", "impostor"}}}}.
std::string curves_json(const EvalReport& report);

// A rank-1 against gallery size study (plots/scale.json): {"sizes": [...], "matchers": {NAME:
// {"rank1": [...], "ms_per_probe": [...]}}}.
struct ScalePoint {
  std::size_t gallery_size = 0;
  double rank1 = 0;
  double ms_per_probe = 0;
};
struct ScaleSeries {
  std::string matcher;
  std::vector<ScalePoint> points;
};

struct PlotResult {
  std::vector<std::string> files;  // PNG names relative to `dir`
  std::string error;               // empty when the plots were drawn
};

// Writes dir/plots/curves.json and dir/plots/plot_eval.py, then runs
// `/usr/bin/python3 plot_eval.py curves.json` (MPUFACE_PYTHON overrides the interpreter) in
// dir/plots. Never throws for a missing python or matplotlib: the error says what to install.
PlotResult draw_eval_plots(const EvalReport& report, const std::filesystem::path& dir);
PlotResult draw_scale_plot(const std::vector<ScaleSeries>& series,
                           const std::filesystem::path& dir);

// The embedded plot_eval.py.
std::string_view plot_script();

}  // namespace mpuface::eval
