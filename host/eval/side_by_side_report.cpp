// The harness's output (side_by_side.hpp): the JSON and the side-by-side table.
#include <algorithm>
#include <cstdio>

#include <nlohmann/json.hpp>

#include "core/format.hpp"
#include "eval/side_by_side.hpp"

namespace mpuface {
namespace {

using nlohmann::json;

const char* normal_name(CorrespondenceNormal n) {
  return n == CorrespondenceNormal::kProbeNormal ? "probe" : "gradient";
}

json rank_json(const RankCount& r) {
  return {{"rate", r.rate()}, {"hits", r.hits}, {"total", r.total}};
}

json basin_json(const MatcherRow& row, const BasinSettings& s) {
  if (!row.basin_error.empty()) return {{"error", row.basin_error}};
  json cells = json::array();
  for (const BasinCell& c : row.basin.cells) {
    cells.push_back({{"angle_deg", c.angle_deg},
                     {"offset_mm", c.offset_mm},
                     {"success_rate", c.success_rate()},
                     {"successes", c.successes},
                     {"trials", c.trials},
                     {"median_rms_mm", c.median_rms_mm},
                     {"max_rms_mm", c.max_rms_mm},
                     {"mean_iterations", c.mean_iterations}});
  }
  json failures = json::array();  // what a failed trial looked like (which way it was moved)
  for (const BasinTrial& t : row.basin.trials) {
    if (t.success) continue;
    const BasinCell& c = row.basin.cells[t.cell];
    const Eigen::Vector3d d = t.offset.translation();
    const Eigen::AngleAxisd aa(t.offset.rotation());
    failures.push_back({{"angle_deg", c.angle_deg},
                        {"offset_mm", c.offset_mm},
                        {"item", t.item},
                        {"translation_mm", {d.x(), d.y(), d.z()}},
                        {"axis", {aa.axis().x(), aa.axis().y(), aa.axis().z()}},
                        {"rms_mm", t.rms_mm},
                        {"iterations", t.iterations},
                        {"inlier_fraction", t.inlier_fraction}});
  }
  return {{"success_mm", s.success_mm}, {"seed", s.seed}, {"cells", cells}, {"failures", failures}};
}

}  // namespace

std::string bench_json(const SideBySideReport& r) {
  json matchers = json::object();
  json basin = json::object();
  for (const MatcherRow& row : r.rows) {
    json m;
    if (!row.error.empty()) {
      m = {{"ms_per_match", nullptr}, {"matches_per_s", nullptr}, {"ratio_vs_kdtree", nullptr},
           {"rank1", nullptr},        {"error", row.error},       {"matcher", row.matcher}};
    } else {
      json cats = json::object();
      for (const auto& [category, count] : row.per_category) cats[category] = rank_json(count);
      m = {{"ms_per_match", row.ms_per_match},
           {"matches_per_s", row.matches_per_s},
           {"ratio_vs_kdtree", row.ratio_vs_kdtree},
           {"rank1", row.rank1.rate()},
           {"rank1_hits", row.rank1.hits},
           {"rank1_total", row.rank1.total},
           {"rank1_per_category", cats},
           {"mean_iterations", row.mean_iterations},
           {"converged_fraction", row.converged_fraction},
           {"mean_inlier_fraction", row.mean_inlier_fraction},
           {"pairs", row.pairs},
           {"wall_ms", row.wall_ms},
           {"cpu_ms_per_match", row.cpu_ms_per_match},
           {"cpu_ratio_vs_kdtree", row.cpu_ratio_vs_kdtree},
           {"prepare_ms", row.prepare_ms},
           {"matcher", row.matcher},
           {"normal", normal_name(row.normal)}};
    }
    matchers[row.name] = m;
    if (row.has_basin || !row.basin_error.empty()) basin[row.name] = basin_json(row, r.basin);
  }
  json out = {
      {"threads", r.threads},
      {"device", r.device},
      {"probe_points", r.probe_points},
      {"iterations", r.iterations},
      {"matchers", matchers},
      {"probe_points_min", r.probe_points_min},
      {"probe_points_max", r.probe_points_max},
      {"probes",
       {{"total", r.probes},
        {"failures", r.probe_failures},
        {"categories", r.categories},
        {"prep_ms_mean", r.probe_prep_ms}}},
      {"gallery",
       {{"items", r.gallery_items},
        {"distinct_subjects", r.distinct_subjects},
        {"repeated_copies", r.repeated_gallery},
        {"rank1_over", r.repeated_gallery ? "distinct subjects only (the copies add throughput)"
                                          : "every gallery item"},
        {"from_cache", r.gallery_from_cache},
        {"enroll_seconds", r.enroll_seconds},
        {"rejected", r.gallery_rejected},
        {"template_kb", r.template_kb},
        {"device_kb", r.device_kb}}},
      {"kdtree_reference",
       {{"listed", r.kdtree_listed},
        {"pairs", r.kdtree_reference_pairs},
        {"ms_per_match", r.kdtree_ms_per_match},
        {"cpu_ms_per_match", r.kdtree_cpu_ms_per_match},
        {"note", r.kdtree_listed ? "kdtree ran on every pair in this run"
                                 : "kdtree not listed: timed on a strided subset of the pairs"}}},
      {"peak_rss_mb", r.peak_rss_mb}};
  if (!basin.empty()) out["basin"] = basin;
  return out.dump(2);
}

std::string bench_table(const SideBySideReport& r) {
  std::string t = format(
      "side by side: %zu probes (%zu failed preparation) x %zu gallery items (%zu distinct "
      "subjects%s, %.0f KiB a template stored, %.0f KiB on the device), %.0f probe points (mean; "
      "%zu-%zu), max %d iterations, "
      "%d threads, %s\n",
      r.probes, r.probe_failures, r.gallery_items, r.distinct_subjects,
      r.repeated_gallery ? ", the rest repeated copies; rank-1 over the distinct ones" : "",
      r.template_kb, r.device_kb, r.probe_points, r.probe_points_min, r.probe_points_max,
      r.iterations, r.threads, r.device.c_str());
  if (!r.kdtree_listed) {
    t += format(
        "kdtree reference: not listed, timed on %zu pairs of the run: %.3f ms/match (CPU %.2f)\n",
        r.kdtree_reference_pairs, r.kdtree_ms_per_match, r.kdtree_cpu_ms_per_match);
  }
  t += "\n| matcher | ms/match | matches/s | x vs kdtree | CPU ms/match | x vs kdtree (CPU) | "
       "iterations | rank-1 |";
  for (const std::string& c : r.categories) t += " " + c + " |";
  t += "\n|---|---:|---:|---:|---:|---:|---:|---:|";
  for (std::size_t i = 0; i < r.categories.size(); ++i) t += "---:|";
  t += "\n";
  for (const MatcherRow& row : r.rows) {
    if (!row.error.empty()) {
      t += "| " + row.name + " | error: " + row.error + " |\n";
      continue;
    }
    t += format("| %s | %.3f | %.0f | %.2f | %.2f | %.2f | %.1f | %zu/%zu |", row.name.c_str(),
                row.ms_per_match, row.matches_per_s, row.ratio_vs_kdtree, row.cpu_ms_per_match,
                row.cpu_ratio_vs_kdtree, row.mean_iterations, row.rank1.hits, row.rank1.total);
    for (const std::string& c : r.categories) {
      const auto it = row.per_category.find(c);
      const RankCount rc = it == row.per_category.end() ? RankCount{} : it->second;
      t += format(" %zu/%zu |", rc.hits, rc.total);
    }
    t += "\n";
  }
  bool header = false;
  for (const MatcherRow& row : r.rows) {
    if (!row.has_basin && row.basin_error.empty()) continue;
    if (!header) {
      t += format(
          "\nconvergence basin: success %% (final RMS against the truth within %g mm of the true "
          "pose's), rotations about random axes x translations in random directions, %d trials a "
          "cell, seed %llu\n",
          r.basin.success_mm, r.basin.trials, static_cast<unsigned long long>(r.basin.seed));
      header = true;
    }
    if (!row.basin_error.empty()) {
      t += "\n" + row.name + ": error: " + row.basin_error + "\n";
      continue;
    }
    std::vector<double> mms;
    for (const BasinCell& c : row.basin.cells) {
      if (std::find(mms.begin(), mms.end(), c.offset_mm) == mms.end()) mms.push_back(c.offset_mm);
    }
    t += "\n| " + row.name + " |";
    for (const double mm : mms) t += format(" %g mm |", mm);
    t += "\n|---|";
    for (std::size_t i = 0; i < mms.size(); ++i) t += "---:|";
    double angle = -1;
    for (const BasinCell& c : row.basin.cells) {
      if (c.angle_deg != angle) {
        angle = c.angle_deg;
        t += format("\n| %g deg |", angle);
      }
      t += format(" %.0f (%d/%d) |", 100 * c.success_rate(), c.successes, c.trials);
    }
    t += "\n";
  }
  return t;
}

}  // namespace mpuface
