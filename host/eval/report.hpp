// What `mpuface eval` writes: report.md, report.json, the per-probe CSV, the score
// files of every matcher and the plots, into one folder.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "eval/eval.hpp"

namespace mpuface::eval {

// {"protocol", "dataset", "seed", "version", ..., "matchers": {NAME: {"ms_per_match", "eer",
// "fnmr_at_fmr_0.01", "fnmr_at_fmr_0.001", "categories": {CATEGORY: {"probes", "hits",
// "rank1", "rank1_ci", "cmc"}}, ...}}} with rank1 as a fraction. Pretty-printed.
std::string report_json(const EvalReport& report);

// The Markdown report: protocol, failures, the rank-1 table (rows in the paper's words, k/n,
// 95 % CI), CMC, verification (EER, FNMR at FMR 1 % and 0.1 %), time per match and per stage,
// and the plots (relative links, when written).
std::string report_markdown(const EvalReport& report, const std::vector<std::string>& plots);

// The rank-1 table alone (rows = categories in the paper's words, one column a matcher), for
// the terminal and the demo.
std::string rank1_table(const EvalReport& report);

// per_probe_<matcher>.csv: label,subject,category,landmarks,acquired,rank,genuine_score,
// best_impostor_score,best_impostor_subject.
std::string per_probe_csv(const EvalReport& report, const MatcherEval& m);

struct WrittenReport {
  std::filesystem::path dir;
  std::vector<std::filesystem::path> files;  // everything written
  std::vector<std::string> plots;            // PNG names relative to dir
  std::string plot_error;                    // why no plots (python3-matplotlib missing, ...)
};

// Writes everything into `dir` (created): report.md, report.json, per_probe_<m>.csv,
// scores_<m>.bob4, scores_<m>.mtx, scores.mask, plots/*.png. Plots need /usr/bin/python3 with
// matplotlib; without it the rest is written and plot_error says why.
WrittenReport write_report(const EvalReport& report, const std::filesystem::path& dir,
                           bool plots = true);

}  // namespace mpuface::eval
