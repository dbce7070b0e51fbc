// mpuface landmarks SCAN | --eval DATASET: the nose tip and inner eye corners of one scan, or the
// detector measured against a dataset's true landmarks (host/eval/landmark_eval.hpp).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>
#include <sstream>

#include <nlohmann/json.hpp>

#include "cli/commands.hpp"
#include "cli/progress.hpp"
#include "cli/scan_options_cli.hpp"
#include "eval/landmark_eval.hpp"
#include "face/prepare_face.hpp"
#include "face/probe.hpp"
#include "mpuface/error.hpp"
#include "mpuface/scan_io.hpp"
#include "service/quality_json.hpp"

namespace mpuface::cli {

namespace {

struct Options {
  std::string scan, dataset, categories;
  bool json = false, list_failures = false, no_fallback = false;
  LandmarkEvalSettings eval;
  ScanOptionsCli read;  // SCAN only: --eval reads its dataset as it is
};

nlohmann::json vec(const Eigen::Vector3d& v) {
  return {v.x(), v.y(), v.z()};
}

// NaN (no measurement) is null in JSON (nlohmann's choice) and "-" in tables.
std::string mm(double v, const char* format = "%.2f") {
  if (!std::isfinite(v)) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

int run_scan(const Options& o) {
  const Scan scan = read_scan(o.scan, scan_read_options(o.read));
  // The preparation every probe gets (prepare_face), so what this prints is what matching uses.
  FaceSettings face = o.eval.face;
  face.landmarks = o.eval.landmarks;
  const PreparedFace prepared = prepare_face(scan, o.scan, face);
  const Scan& clean = prepared.clean;
  const double clean_ms = prepared.locate_ms + prepared.clean_ms;
  const LandmarkResult& r = prepared.landmarks;
  const ScanQuality& q = prepared.quality;
  const std::array<const DetectedLandmark*, 3> found = {&r.nose_tip, &r.right_eye_inner,
                                                        &r.left_eye_inner};
  const Eigen::Matrix4d m = r.to_canonical.matrix();
  if (o.json) {
    // to_canonical: the 4x4 matrix, row by row (null without landmarks).
    nlohmann::json out = {{"path", o.scan},
                          {"method", landmark_method_name(r.method)},
                          {"confidence", r.confidence},
                          {"reason", r.reason},
                          {"ms", r.ms},
                          {"clean_ms", clean_ms},
                          {"points", clean.points.size()},
                          {"quality", service::quality_json(acquisition_quality(
                                          q, prepared.location, prepared.landmarks))},
                          {"landmarks", nlohmann::json::object()},
                          {"to_canonical", nullptr}};
    out["quality"]["region_points"] = prepared.region_points;
    for (std::size_t k = 0; k < found.size(); ++k) {
      out["landmarks"][kEvalLandmarks[k]] = {{"found", found[k]->found},
                                             {"position", vec(found[k]->position)},
                                             {"confidence", found[k]->confidence}};
    }
    if (r.ok()) {
      out["to_canonical"] = nlohmann::json::array();
      for (int i = 0; i < 4; ++i) {
        out["to_canonical"].push_back(nlohmann::json::array({m(i, 0), m(i, 1), m(i, 2), m(i, 3)}));
      }
    }
    std::printf("%s\n", out.dump(2).c_str());
    return 0;
  }
  std::printf("%s: %zu points after cleaning\n", o.scan.c_str(), clean.points.size());
  std::printf("  method      %s (confidence %.2f)\n", landmark_method_name(r.method), r.confidence);
  if (!r.reason.empty()) std::printf("  reason      %s\n", r.reason.c_str());
  std::printf("  sensor      %zu points, spacing %.2f mm, depth step %.2f mm, noise %.2f mm\n",
              q.points, q.spacing_mm, q.depth_step_mm, q.noise_mm);
  std::printf("  face        %s (%zu points in its region)\n",
              prepared.location.found ? prepared.location.reason.c_str() : "not located",
              prepared.region_points);
  for (std::size_t k = 0; k < found.size(); ++k) {
    const DetectedLandmark& d = *found[k];
    if (!d.found) {
      std::printf("  %-16s not found\n", kEvalLandmarks[k]);
      continue;
    }
    std::printf("  %-16s %9.2f %9.2f %9.2f mm (confidence %.2f)\n", kEvalLandmarks[k],
                d.position.x(), d.position.y(), d.position.z(), d.confidence);
  }
  if (r.ok()) {
    std::printf("  to canonical (rows of R | t):\n");
    for (int i = 0; i < 3; ++i) {
      std::printf("    %9.5f %9.5f %9.5f | %9.2f\n", m(i, 0), m(i, 1), m(i, 2), m(i, 3));
    }
  }
  std::printf("  time        locate %.0f ms, clean %.0f ms, landmarks %.0f ms\n",
              prepared.locate_ms, prepared.clean_ms, r.ms);
  return 0;
}

nlohmann::json stats_json(const CategoryLandmarkStats& c) {
  nlohmann::json j = {{"scans", c.scans},
                      {"gross_failure_rate", c.gross_failure_rate},
                      {"ms_per_scan", c.ms_per_scan},
                      {"gross_failures", c.gross_failures},
                      {"fallbacks", c.fallbacks},
                      {"failed", c.failed},
                      {"landmarks", nlohmann::json::object()}};
  for (std::size_t k = 0; k < kEvalLandmarks.size(); ++k) {
    const ErrorStats& e = c.landmarks[k];
    j["landmarks"][kEvalLandmarks[k]] = {
        {"median_mm", e.median_mm}, {"p95_mm", e.p95_mm}, {"max_mm", e.max_mm}, {"count", e.count}};
  }
  return j;
}

void print_row(const CategoryLandmarkStats& c) {
  std::printf("%-10s %6zu %7.1f %8zu %8.0f", c.category.c_str(), c.scans,
              100.0 * c.gross_failure_rate, c.fallbacks, c.ms_per_scan);
  for (const ErrorStats& e : c.landmarks) {
    std::printf(" %17s", (mm(e.median_mm) + " / " + mm(e.p95_mm)).c_str());
  }
  std::printf("\n");
}

std::string errors_text(const ScanLandmarkRecord& r) {
  std::string s;
  for (std::size_t k = 0; k < kEvalLandmarks.size(); ++k) {
    s += std::string(k ? ", " : "") + kEvalLandmarks[k] + " " +
         (r.error_mm[k] ? mm(*r.error_mm[k], "%.1f") + " mm" : "-");
  }
  return s;
}

int run_eval(Options& o) {
  std::stringstream list(o.categories);
  for (std::string c; std::getline(list, c, ',');) {
    if (!c.empty()) o.eval.categories.push_back(c);
  }
  const std::filesystem::path manifest = resolve_manifest(o.dataset);
  std::optional<ProgressBar> bar;  // made by the first call (done = 0), which gives the total
  const LandmarkEvalReport r =
      evaluate_landmarks(manifest, o.eval, [&bar](std::size_t done, std::size_t total) {
        if (!bar) bar.emplace("landmarks", total);
        bar->update(done);
      });
  if (bar) bar->finish();
  if (o.json) {
    const LandmarkSettings& l = o.eval.landmarks;
    nlohmann::json out = {{"manifest", manifest.string()},
                          {"seconds", r.seconds},
                          {"settings",
                           {{"gross_mm", o.eval.gross_mm},
                            {"coarse_level", l.coarse_level},
                            {"fine_level", l.fine_level},
                            {"sample_spacing_mm", l.sample_spacing_mm},
                            {"fallback", l.fallback}}},
                          {"categories", nlohmann::json::object()},
                          {"all", stats_json(r.all)},
                          {"failures", nlohmann::json::array()}};
    for (const CategoryLandmarkStats& c : r.categories)
      out["categories"][c.category] = stats_json(c);
    for (const ScanLandmarkRecord& s : r.scans) {
      if (!s.gross) continue;
      nlohmann::json errors = nlohmann::json::object();
      for (std::size_t k = 0; k < kEvalLandmarks.size(); ++k) {
        errors[kEvalLandmarks[k]] = s.error_mm[k] ? nlohmann::json(*s.error_mm[k]) : nullptr;
      }
      out["failures"].push_back({{"path", s.path},
                                 {"category", s.category},
                                 {"method", landmark_method_name(s.method)},
                                 {"reason", s.reason},
                                 {"errors_mm", errors}});
    }
    std::printf("%s\n", out.dump(2).c_str());
    return 0;
  }
  std::printf("%s: %zu scans in %.1f s; gross failure: no landmarks or an error > %.1f mm\n",
              manifest.string().c_str(), r.scans.size(), r.seconds, o.eval.gross_mm);
  std::printf("%-10s %6s %7s %8s %8s", "category", "scans", "gross%", "fallback", "ms/scan");
  for (const char* name : kEvalLandmarks) std::printf(" %17s", name);
  std::printf("\n%-43s", "");
  for (std::size_t k = 0; k < kEvalLandmarks.size(); ++k) std::printf(" %17s", "median / p95 mm");
  std::printf("\n");
  for (const CategoryLandmarkStats& c : r.categories) print_row(c);
  print_row(r.all);
  if (o.list_failures) {
    std::printf("gross failures: %zu\n", r.all.gross_failures);
    for (const ScanLandmarkRecord& s : r.scans) {
      if (!s.gross) continue;
      std::printf("  %s (%s): %s; %s%s%s\n", s.path.c_str(), s.category.c_str(),
                  landmark_method_name(s.method), errors_text(s).c_str(),
                  s.reason.empty() ? "" : "; ", s.reason.c_str());
    }
  }
  return 0;
}

}  // namespace

void add_landmarks_command(CLI::App& app, const GlobalOptions&, Handler& handler) {
  auto* cmd = app.add_subcommand(
      "landmarks", "Detect the nose tip and inner eye corners, or evaluate them on a dataset");
  auto o = std::make_shared<Options>();
  LandmarkSettings& l = o->eval.landmarks;
  auto* scan = cmd->add_option("SCAN", o->scan, "Scan file");
  auto* eval = cmd->add_option(
      "--eval", o->dataset, "Evaluate on a dataset: a folder with manifest.csv, or the manifest");
  scan->excludes(eval);
  cmd->add_option("--categories", o->categories, "Comma-separated categories (default: all)")
      ->needs(eval);
  cmd->add_flag("--list-failures", o->list_failures, "List the gross failures")->needs(eval);
  cmd->add_option("--gross-mm", o->eval.gross_mm, "Error that makes a gross failure (mm)")
      ->check(CLI::Range(0.1, 1000.0))
      ->capture_default_str();
  cmd->add_option("--threads", o->eval.threads, "Threads over scans (0 = all cores)")
      ->check(CLI::Range(0, 1024));
  cmd->add_option("--coarse-level", l.coarse_level, "MPU level L1 (nose-tip regions)")
      ->check(CLI::Range(1, 12))
      ->capture_default_str();
  cmd->add_option("--fine-level", l.fine_level, "MPU level L2 (nose refinement, eye corners)")
      ->check(CLI::Range(1, 12))
      ->capture_default_str();
  cmd->add_option("--spacing", l.sample_spacing_mm, "Surface sample spacing (mm)")
      ->check(CLI::Range(0.25, 20.0))
      ->capture_default_str();
  cmd->add_flag("--no-fallback", o->no_fallback, "No symmetry fallback when HK detection fails");
  cmd->add_flag("--json", o->json, "Machine-readable output");
  add_scan_read_options(cmd, o->read);
  cmd->callback([&handler, o] {
    handler = [o] {
      if (o->scan.empty() && o->dataset.empty()) {
        throw Error(ErrorKind::kUsage, "landmarks needs a SCAN or --eval DATASET");
      }
      LandmarkSettings& s = o->eval.landmarks;
      if (s.fine_level < s.coarse_level) {
        throw Error(ErrorKind::kUsage, "--fine-level " + std::to_string(s.fine_level) +
                                           " is below --coarse-level " +
                                           std::to_string(s.coarse_level));
      }
      s.fallback = !o->no_fallback;
      return o->dataset.empty() ? run_scan(*o) : run_eval(*o);
    };
  });
}

}  // namespace mpuface::cli
