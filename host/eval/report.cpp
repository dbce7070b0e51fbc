// The report folder of `mpuface eval` (report.hpp): the per-probe CSV, the score files and the
// order everything is written in. The JSON and Markdown bodies live in report_json.cpp and
// report_markdown.cpp.
#include "eval/report.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <set>
#include <system_error>

#include "eval/plots.hpp"
#include "eval/report_detail.hpp"
#include "eval/score_files.hpp"
#include "mpuface/error.hpp"

namespace mpuface::eval {
namespace detail {

std::vector<std::string> report_categories(const EvalReport& report) {
  std::vector<std::string> out = report.categories;
  for (const MatcherEval& m : report.matchers) {
    for (const auto& [category, id] : m.categories) {
      if (std::find(out.begin(), out.end(), category) == out.end()) out.push_back(category);
    }
  }
  return out;
}

const Identification* find_category(const MatcherEval& m, const std::string& category) {
  const auto it = m.categories.find(category);
  return it == m.categories.end() ? nullptr : &it->second;
}

const MatcherEval* kdtree_reference(const EvalReport& report) {
  for (const MatcherEval& m : report.matchers) {
    if (m.name == "kdtree" && m.error.empty() && m.ms_per_match > 0) return &m;
  }
  return nullptr;
}

double speedup_vs_kdtree(const EvalReport& report, const MatcherEval& m) {
  const MatcherEval* ref = kdtree_reference(report);
  if (ref == nullptr || !m.error.empty() || !(m.ms_per_match > 0)) return 0;
  return ref->ms_per_match / m.ms_per_match;  // as ratio_vs_kdtree of `mpuface bench`
}

std::string number_text(double value) {
  if (!std::isfinite(value)) return "";
  char buf[64];
  const auto result = std::to_chars(buf, buf + sizeof buf, value);
  return std::string(buf, result.ptr);
}

}  // namespace detail

namespace {

// RFC 4180: a field holding a comma, a quote or a line break is quoted, its quotes doubled.
std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\r\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + '"';
}

// File names from matcher names: [a-z0-9-] kept (ASCII letters lower-cased first), anything
// else '_', and a suffix when two matchers would share a name.
std::string file_stem(const std::string& name, std::set<std::string>& used) {
  std::string s;
  for (char c : name) {
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
    const bool keep = (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '-';
    s += keep ? c : '_';
  }
  if (s.empty()) s = "_";
  std::string stem = s;
  for (int i = 2; !used.insert(stem).second; ++i) stem = s + "-" + std::to_string(i);
  return stem;
}

void write_text(const std::filesystem::path& path, const std::string& text,
                std::vector<std::filesystem::path>& written) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw Error(ErrorKind::kIo, path.string() + ": cannot open for writing");
  out.write(text.data(), static_cast<std::streamsize>(text.size()));
  out.close();
  if (!out) throw Error(ErrorKind::kIo, path.string() + ": write failed");
  written.push_back(path);
}

bool same_layout(const ScoreMatrix& a, const ScoreMatrix& b) {
  return a.probe_labels == b.probe_labels && a.probe_subjects == b.probe_subjects &&
         a.gallery_labels == b.gallery_labels && a.gallery_subjects == b.gallery_subjects;
}

}  // namespace

std::string per_probe_csv(const EvalReport& report, const MatcherEval& m) {
  std::string out =
      "label,subject,category,landmarks,acquired,rank,genuine_score,best_impostor_score,"
      "best_impostor_subject\n";
  if (m.ranks.empty() && !m.error.empty()) return out;  // the matcher did not run
  if (m.ranks.size() != report.probes.size()) {
    throw Error(ErrorKind::kInternal,
                detail::format("per-probe CSV of matcher '%s': %zu ranks for %zu probes",
                               m.name.c_str(), m.ranks.size(), report.probes.size()));
  }
  for (std::size_t i = 0; i < m.ranks.size(); ++i) {
    const ProbeOutcome& p = report.probes[i];
    const ProbeRank& r = m.ranks[i];
    // rank 0 (no mate or not compared: a miss at every rank) and NaN scores are left empty.
    out += csv_field(p.label) + ',' + csv_field(p.subject) + ',' + csv_field(p.category) + ',' +
           csv_field(p.landmarks) + ',' + (p.acquired ? "true" : "false") + ',' +
           (r.rank > 0 ? std::to_string(r.rank) : std::string()) + ',' +
           detail::number_text(r.genuine) + ',' + detail::number_text(r.best_impostor) + ',' +
           csv_field(r.best_impostor_subject) + '\n';
  }
  return out;
}

WrittenReport write_report(const EvalReport& report, const std::filesystem::path& dir, bool plots) {
  WrittenReport w;
  w.dir = dir;
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir)) {
    throw Error(ErrorKind::kIo, dir.string() + ": cannot create the report folder" +
                                    (ec ? ": " + ec.message() : std::string()));
  }
  write_text(dir / "report.json", report_json(report) + "\n", w.files);

  // Score files for every matcher that ran (bob 4-column and OpenBR/BEE, evaluation-anchors.md
  // Sect. 3). One mask serves every matcher on the same (probe, template) layout.
  std::set<std::string> used;
  const ScoreMatrix* mask_layout = nullptr;
  for (const MatcherEval& m : report.matchers) {
    const std::string stem = file_stem(m.name, used);
    if (!m.error.empty()) continue;
    write_text(dir / ("per_probe_" + stem + ".csv"), per_probe_csv(report, m), w.files);
    const std::filesystem::path bob = dir / ("scores_" + stem + ".bob4");
    write_bob4(m.scores, bob);
    w.files.push_back(bob);
    const std::filesystem::path mtx = dir / ("scores_" + stem + ".mtx");
    write_bee_mtx(m.scores, mtx, "gallery", "probes");
    w.files.push_back(mtx);
    std::filesystem::path mask;
    if (mask_layout == nullptr) {
      mask_layout = &m.scores;
      mask = dir / "scores.mask";
    } else if (!same_layout(*mask_layout, m.scores)) {
      mask = dir / ("scores_" + stem + ".mask");  // a matrix of its own shape needs its own mask
    }
    if (!mask.empty()) {
      write_bee_mask(m.scores, mask, "gallery", "probes");
      w.files.push_back(mask);
    }
  }

  if (plots) {
    const PlotResult pr = draw_eval_plots(report, dir);
    w.plots = pr.files;
    w.plot_error = pr.error;
    for (const char* aux : {"plots/curves.json", "plots/plot_eval.py"}) {
      if (std::filesystem::is_regular_file(dir / aux, ec)) w.files.push_back(dir / aux);
    }
    for (const std::string& f : pr.files) w.files.push_back(dir / f);
    if (!report.scale.empty()) {
      std::vector<ScaleSeries> series;
      for (const ScaleRow& r : report.scale) {
        if (series.empty() || series.back().matcher != r.matcher) series.push_back({r.matcher, {}});
        series.back().points.push_back({r.gallery_size, r.id.rank1, r.ms_per_probe});
      }
      const PlotResult sp = draw_scale_plot(series, dir);
      for (const std::string& f : sp.files) {
        w.plots.push_back(f);
        w.files.push_back(dir / f);
      }
      if (!sp.error.empty() && w.plot_error.empty()) w.plot_error = sp.error;
    }
  }

  // Last, so that it links the plots that were drawn (or says why there are none).
  std::string md = report_markdown(report, w.plots);
  if (plots && w.plots.empty()) {
    md += "\n## Plots\n\nNot drawn: " + (w.plot_error.empty() ? "no plots" : w.plot_error) + "\n";
  }
  write_text(dir / "report.md", md, w.files);
  return w;
}

}  // namespace mpuface::eval
