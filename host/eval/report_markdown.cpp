// report.md and the terminal rank-1 table (report.hpp). Terms after ISO/IEC 19795-1 (FTE, FTA,
// FMR, FNMR), the EER as bob.measure reports it, rank-1 with its 95 % Clopper-Pearson interval
// (with 61 subjects the interval matters as much as the rate; bob.measure guide).
#include <algorithm>
#include <numeric>

#include "eval/report.hpp"
#include "eval/report_detail.hpp"

namespace mpuface::eval {
namespace {

using detail::format;

// A table cell: a '|' would end the cell and a line break the row.
std::string cell(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '|') {
      out += "\\|";
    } else {
      out += (c == '\n' || c == '\r') ? ' ' : c;
    }
  }
  return out;
}

std::string row(const std::vector<std::string>& cells) {
  std::string out = "|";
  for (const std::string& c : cells) out += " " + c + " |";
  return out + "\n";
}

std::string rule(std::size_t columns) {
  std::string out = "|:---|";
  for (std::size_t i = 1; i < columns; ++i) out += "---:|";
  return out + "\n";
}

std::string pct(double fraction, int decimals = 1) {
  return format("%.*f %%", decimals, 100.0 * fraction);
}

// "93.4 % (57/61)", with " [84.1, 98.2]" (the interval in percent) when `ci`.
std::string rank1_cell(const Identification* id, bool ci) {
  if (id == nullptr) return "—";
  std::string s =
      format("%s (%zu/%zu)", id->probes ? pct(id->rank1).c_str() : "—", id->hits, id->probes);
  if (ci) s += format(" [%.1f, %.1f]", 100.0 * id->rank1_ci.lo, 100.0 * id->rank1_ci.hi);
  return s;
}

std::string header(const EvalReport& r) {
  std::string name = r.dataset_name.empty() ? r.dataset : r.dataset_name;
  std::string out = "# mpuface evaluation" + (name.empty() ? "" : ": " + name) + "\n\n";
  std::size_t acquired = 0, other_frames = 0;
  for (const ProbeOutcome& p : r.probes) {
    acquired += p.acquired ? 1 : 0;
    other_frames += p.frames > 1 ? 1 : 0;
  }
  std::vector<std::string> names;
  for (const MatcherEval& m : r.matchers) names.push_back(m.name);
  const std::string matchers = std::accumulate(
      names.begin(), names.end(), std::string(),
      [](std::string a, const std::string& b) { return a.empty() ? b : a + ", " + b; });
  out += "| | |\n|:---|:---|\n";
  out += row(
      {"Dataset", cell(r.dataset + (r.dataset_name.empty() ? "" : " (" + r.dataset_name + ")"))});
  out += row({"Protocol", cell(r.protocol)});
  out += row({"Seed", r.has_seed ? std::to_string(r.seed) : "unknown"});
  out += row({"Version", cell(r.version)});
  out += row({"Started (UTC)", cell(r.started_utc)});
  out += row({"Device",
              cell(r.device.empty() ? "default" : r.device) + format(", %d threads", r.threads)});
  out += row({"Height weighting", cell(r.weighting)});
  out += row({"Score normalisation", cell(r.normalisation)});
  out += row({"Gallery", format("%zu subjects enrolled from %zu scans", r.gallery_subjects.size(),
                                r.gallery_scans)});
  out += row({"Probes", format("%zu (%zu matched, %zu failed to acquire), %.0f points on average; "
                               "%zu also matched in other frames, each template keeping its best",
                               r.probes.size(), acquired, r.failed_to_acquire, r.probe_points,
                               other_frames)});
  out += row({"Matchers", cell(matchers)});
  return out;
}

std::string failures(const EvalReport& r) {
  std::string out =
      "\n## Failures\n\nCounted, not hidden (ISO/IEC 19795-1): a gallery scan that cannot be "
      "enrolled leaves its subject's probes without a mate; a probe whose landmarks are not "
      "found is a miss at every rank and is left out of FMR and FNMR.\n\n";
  const std::size_t fte = r.failed_to_enroll.size();
  out += format("- Failure to enroll: %zu of %zu gallery scans", fte, r.gallery_scans);
  out += r.gallery_scans ? " (" + pct(double(fte) / double(r.gallery_scans)) + ").\n" : ".\n";
  for (const std::string& f : r.failed_to_enroll) out += "  - " + cell(f) + "\n";
  out += format("- Failure to acquire: %zu of %zu probes", r.failed_to_acquire, r.probes.size());
  out += r.probes.empty()
             ? ".\n"
             : " (" + pct(double(r.failed_to_acquire) / double(r.probes.size())) + ").\n";
  std::size_t fallback = 0;
  for (const ProbeOutcome& p : r.probes) {
    if (!p.acquired) out += "  - " + cell(p.label) + ": " + cell(p.landmarks) + "\n";
    if (p.landmarks == "fallback") ++fallback;
  }
  if (fallback)
    out += format("- Landmarks from the fallback detector: %zu probe%s.\n", fallback,
                  fallback == 1 ? "" : "s");
  for (const MatcherEval& m : r.matchers) {
    if (!m.error.empty())
      out += "- Matcher " + cell(m.name) + " did not run: " + cell(m.error) + "\n";
  }
  return out;
}

std::string rank1_section(const EvalReport& r) {
  std::string out =
      "\n## Identification: rank-1\n\nRank-1 rate (hits/probes) [95 % Clopper-Pearson "
      "interval]; every probe counts, failures as misses.\n\n";
  std::vector<std::string> head = {"Probes"};
  for (const MatcherEval& m : r.matchers) head.push_back(cell(m.name));
  out += row(head) + rule(head.size());
  auto add = [&](const std::string& label, const std::string* category) {
    std::vector<std::string> cells = {label};
    for (const MatcherEval& m : r.matchers) {
      if (!m.error.empty()) {
        cells.push_back("error");
      } else {
        cells.push_back(rank1_cell(category ? detail::find_category(m, *category) : &m.all, true));
      }
    }
    out += row(cells);
  };
  for (const std::string& c : detail::report_categories(r)) add(cell(category_label(c)), &c);
  add("**all**", nullptr);
  return out;
}

std::string cmc_section(const EvalReport& r) {
  std::size_t longest = 0;
  for (const MatcherEval& m : r.matchers) longest = std::max(longest, m.all.cmc.size());
  std::vector<std::size_t> ranks;
  for (std::size_t k : {1, 2, 3, 5, 10}) {
    if (k <= std::max<std::size_t>(longest, 1)) ranks.push_back(k);
  }
  std::string out = "\n## CMC (all probes)\n\nShare of probes whose mate is within rank k.\n\n";
  std::vector<std::string> head = {"Matcher"};
  for (std::size_t k : ranks) head.push_back(format("rank %zu", k));
  out += row(head) + rule(head.size());
  for (const MatcherEval& m : r.matchers) {
    std::vector<std::string> cells = {cell(m.name)};
    for (std::size_t k : ranks) {
      if (!m.error.empty()) {
        cells.push_back(k == 1 ? "error: " + cell(m.error) : "");
      } else {
        cells.push_back(k <= m.all.cmc.size() ? pct(m.all.cmc[k - 1]) : "—");
      }
    }
    out += row(cells);
  }
  return out;
}

std::string verification_section(const EvalReport& r) {
  std::string out =
      "\n## Verification\n\nAll genuine and impostor (probe, template) pairs. EER = (FMR + FNMR) "
      "/ 2 where they are closest (bob.measure); FNMR at FMR = t is the smallest FNMR with FMR "
      "<= t (with fewer than 1/t impostor pairs that means FMR = 0). Each rate is followed by "
      "the score threshold that gives it (accept at score >= threshold, as `mpuface verify "
      "--threshold` does).\n\n";
  const std::vector<std::string> head = {"Matcher",          "EER",     "FNMR @ FMR 1 %",
                                         "FNMR @ FMR 0.1 %", "genuine", "impostor"};
  const auto at = [](double rate, double threshold) {
    return pct(rate, 2) + format(" (%.4f)", threshold);
  };
  out += row(head) + rule(head.size());
  for (const MatcherEval& m : r.matchers) {
    if (!m.error.empty()) {
      out += row({cell(m.name), "error: " + cell(m.error), "", "", "", ""});
      continue;
    }
    const Verification& v = m.verify;
    out += row({cell(m.name), at(v.eer, v.eer_threshold),
                at(v.fnmr_at_fmr_1e2, v.threshold_at_fmr_1e2),
                at(v.fnmr_at_fmr_1e3, v.threshold_at_fmr_1e3), std::to_string(v.genuine),
                std::to_string(v.impostor)});
  }
  return out;
}

std::string speed_section(const EvalReport& r) {
  const bool ref = detail::kdtree_reference(r) != nullptr;
  std::string out = "\n## Speed\n\nWall-clock and CPU time per (probe, template) match.\n\n";
  std::vector<std::string> head = {"Matcher", "ms per match", "CPU ms per match", "pairs",
                                   "wall s"};
  if (ref) head.push_back("speed-up vs kdtree");
  out += row(head) + rule(head.size());
  for (const MatcherEval& m : r.matchers) {
    std::vector<std::string> cells = {cell(m.name)};
    if (!m.error.empty()) {
      cells.push_back("error: " + cell(m.error));
      cells.resize(head.size());
    } else {
      cells.push_back(format("%.3g", m.ms_per_match));
      cells.push_back(format("%.3g", m.cpu_ms_per_match));
      cells.push_back(std::to_string(m.pairs));
      cells.push_back(format("%.1f", m.wall_s));
      if (ref) cells.push_back(format("%.2f×", detail::speedup_vs_kdtree(r, m)));
    }
    out += row(cells);
  }
  return out;
}

std::string stage_section(const EvalReport& r) {
  if (r.stages.empty()) return "";
  std::string out = "\n## Time per stage\n\n" + row({"Stage", "s"}) + rule(2);
  double total = 0;
  for (const StageTime& s : r.stages) {
    out += row({cell(s.stage), format("%.2f", s.seconds)});
    total += s.seconds;
  }
  return out + row({"**total**", format("%.2f", total)});
}

// Rank-1 against gallery size (the scale study), one row a (matcher, size).
std::string scale_section(const EvalReport& report) {
  if (report.scale.empty()) return "";
  std::string out = "\n## Rank-1 against gallery size\n\n" +
                    format(
                        "%zu distractor templates joined the gallery; every probe is scored "
                        "against the first N gallery columns (the enrolled subjects first). "
                        "Time per probe = ms per match x N (full matching).\n\n",
                        report.distractor_templates) +
                    row({"matcher", "gallery size", "rank-1", "95 % CI", "ms per probe"}) +
                    row({"---", "---", "---", "---", "---"});
  for (const ScaleRow& r : report.scale) {
    out += row({cell(r.matcher), format("%zu", r.gallery_size),
                format("%.1f %% (%zu/%zu)", 100 * r.id.rank1, r.id.hits, r.id.probes),
                format("[%.1f, %.1f]", 100 * r.id.rank1_ci.lo, 100 * r.id.rank1_ci.hi),
                format("%.1f", r.ms_per_probe)});
  }
  return out;
}

}  // namespace

std::string report_markdown(const EvalReport& report, const std::vector<std::string>& plots) {
  std::string out = header(report) + failures(report) + rank1_section(report) +
                    cmc_section(report) + verification_section(report) +
                    detail::open_set_section(report) + detail::calibrated_section(report) +
                    speed_section(report) + scale_section(report) + stage_section(report);
  if (!plots.empty()) {
    out += "\n## Plots\n\n";
    for (const std::string& p : plots) {
      const std::string alt = std::filesystem::path(p).stem().string();
      out += "![" + alt + "](" + p + ")\n\n";
    }
  }
  return out;
}

std::string rank1_table(const EvalReport& report) {
  // Rows of cells, then padded to each column's widest cell (counted in UTF-8 code points).
  std::vector<std::vector<std::string>> rows;
  std::vector<std::string> head = {"probes"};
  for (const MatcherEval& m : report.matchers) head.push_back(m.name);
  rows.push_back(head);
  auto add = [&](const std::string& label, const std::string* category) {
    std::vector<std::string> cells = {label};
    for (const MatcherEval& m : report.matchers) {
      cells.push_back(
          !m.error.empty()
              ? "error"
              : rank1_cell(category ? detail::find_category(m, *category) : &m.all, false));
    }
    rows.push_back(cells);
  };
  for (const std::string& c : detail::report_categories(report)) add(category_label(c), &c);
  add("all", nullptr);
  std::vector<std::string> speed = {"ms/match"};
  for (const MatcherEval& m : report.matchers) {
    speed.push_back(m.error.empty() ? format("%.3g", m.ms_per_match) : "—");
  }
  rows.push_back(speed);

  auto width = [](const std::string& s) {
    return static_cast<std::size_t>(
        std::count_if(s.begin(), s.end(), [](char c) { return (c & 0xC0) != 0x80; }));
  };
  std::vector<std::size_t> widths(head.size(), 0);
  for (const auto& r : rows) {
    for (std::size_t i = 0; i < r.size(); ++i) widths[i] = std::max(widths[i], width(r[i]));
  }
  std::string out;
  for (const auto& r : rows) {
    std::string line;
    for (std::size_t i = 0; i < r.size(); ++i) {
      line += r[i];
      if (i + 1 < r.size()) line += std::string(widths[i] - width(r[i]) + 2, ' ');
    }
    out += line + "\n";
  }
  for (const MatcherEval& m : report.matchers) {
    if (!m.error.empty()) out += m.name + ": " + m.error + "\n";
  }
  return out;
}

}  // namespace mpuface::eval
