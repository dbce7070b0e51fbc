// mpuface demo: the longest end-to-end pipeline that exists, on the built-in model with no data
// files: device self-test, a synthetic GavabDB-layout dataset, its statistics and renders,
// landmark detection against its truth, then the evaluation (host/eval): enrollment of the
// frontal1 scans, every other capture identified, adaptive against kdtree, a report with plots.
#include <cstdarg>
#include <cstdio>
#include <optional>

#include <nlohmann/json.hpp>

#include "cl/devices.hpp"
#include "cl/selftest.hpp"
#include "cli/commands.hpp"
#include "cli/progress.hpp"
#include "eval/eval.hpp"
#include "eval/landmark_eval.hpp"
#include "eval/report.hpp"
#include "geometry/scan_stats.hpp"
#include "mpuface/scan_io.hpp"
#include "store/gallery_store.hpp"
#include "synth/dataset.hpp"
#include "synth/render.hpp"

namespace mpuface::cli {

namespace {

struct DemoOptions {
  synth::SynthSettings synth;  // subjects, seed, out; the rest SynthSettings' defaults
  bool json = false;
};

// Where the walk-through's text goes: stdout, or stderr under --json (stdout then carries the
// JSON summary alone). One demo runs at a time in a process.
std::FILE* g_text = stdout;

[[gnu::format(printf, 1, 2)]] void say(const char* format, ...) {
  std::va_list args;
  va_start(args, format);
  std::vfprintf(g_text, format, args);
  va_end(args);
}

// 1: the device mpuface uses, self-tested.
cl::SelfTestResult demo_devices(const GlobalOptions& global) {
  say("== 1. OpenCL devices\n");
  const auto devices = cl::list_devices();
  const cl::DeviceInfo chosen = cl::select_device(devices, global.device);
  const cl::SelfTestResult st = cl::run_selftest(chosen);
  say("   [%d] %s / %s: self-test %s (%.2f ms)\n", chosen.index, chosen.platform.c_str(),
      chosen.name.c_str(), st.pass ? "PASS" : "FAIL", st.ms);
  return st;
}

// 2: the synthetic dataset, written to `dataset`.
synth::SynthReport demo_dataset(const synth::SynthSettings& s,
                                const std::filesystem::path& dataset) {
  say("== 2. synthetic dataset: %d subjects x 9 GavabDB captures, built-in model, "
      "%s preset\n",
      s.subjects, s.preset.c_str());
  synth::SynthSettings settings = s;
  settings.out = dataset;
  ProgressBar bar("   synth", static_cast<std::size_t>(s.subjects) * 9);
  const synth::SynthReport r = synth::generate_dataset(
      settings, [&bar](std::size_t done, std::size_t) { bar.update(done); });
  bar.finish();
  say("   %zu scans in %.1f s (%.0f ms a scan), %zu-%zu points, in %s\n", r.scans,
      r.model_seconds + r.scan_seconds, 1000.0 * r.scan_seconds / static_cast<double>(r.scans),
      r.min_points, r.max_points, dataset.string().c_str());
  return r;
}

// 3 and 4: the first scan's statistics, and cara1's captures rendered with the true landmarks.
void demo_stats_and_renders(const synth::SynthReport& r, const std::filesystem::path& dataset,
                            const std::filesystem::path& out) {
  say("== 3. scan statistics (cara1_frontal1)\n");
  const ManifestEntry& first = r.manifest.entries.front();
  const ScanStats stats = compute_stats(read_scan(dataset / first.path));
  say("   %zu points, %zu triangles, spacing %.2f mm, %zu boundary loops\n", stats.points,
      stats.triangles, stats.spacing_mm, stats.boundary_loops);

  say("== 4. renders with the true landmarks\n");
  for (const ManifestEntry& e : r.manifest.entries) {
    if (e.subject != "cara1") continue;
    const std::filesystem::path png = out / (e.subject + "_" + e.category + ".png");
    synth::write_png(synth::render_scan(read_scan(dataset / e.path), synth::landmark_markers(e)),
                     png);
    say("   %s\n", png.string().c_str());
  }
}

// 5: landmark detection on the neutral and one expression category against the truth.
void demo_landmarks(const std::filesystem::path& dataset) {
  say("== 5. landmarks (HK curvature on coarse MPU levels) against the truth\n");
  LandmarkEvalSettings ls;
  ls.categories = {"frontal1", "sonrisa"};  // neutral, expression
  std::optional<ProgressBar> lm_bar;        // the total is known at the first call
  const LandmarkEvalReport lr =
      evaluate_landmarks(dataset / "manifest.csv", ls, [&](std::size_t done, std::size_t total) {
        if (!lm_bar) lm_bar.emplace("   landmarks", total);
        lm_bar->update(done);
      });
  if (lm_bar) lm_bar->finish();
  say("   %zu scans, %.0f ms a scan: nose tip median %.1f mm, inner eye corners %.1f / %.1f "
      "mm\n   (the built-in face's eye-corner vertex lies ~9 mm from its socket pit; see "
      "docs/benchmarks.md), %zu without landmarks\n",
      lr.all.scans, lr.all.ms_per_scan, lr.all.landmarks[0].median_mm,
      lr.all.landmarks[1].median_mm, lr.all.landmarks[2].median_mm, lr.all.failed);
}

// 6: the evaluation, adaptive against kdtree, its report written under out/report; false when a
// matcher failed.
bool demo_evaluation(const std::filesystem::path& dataset, const std::filesystem::path& out,
                     const std::filesystem::path& cache_dir, const GlobalOptions& global,
                     nlohmann::json& summary) {
  say("== 6. evaluation: enroll frontal1 (MPU implicit, landmarks, canonical upper "
      "face baked), probe with every other capture, adaptive (OpenCL) against kdtree\n");
  eval::EvalSettings es;
  es.dataset = dataset;
  es.matchers = {"adaptive", "kdtree"};
  es.device = global.device;
  es.cache_dir = cache_dir;
  StageProgress progress;
  const eval::EvalReport report =
      eval::run_eval(es, [&progress](const std::string& stage, std::size_t done,
                                     std::size_t total) { progress("   " + stage, done, total); });
  const eval::WrittenReport written = eval::write_report(report, out / "report");
  say("%s", eval::rank1_table(report).c_str());
  bool matched = true;
  double adaptive_ms = 0, kdtree_ms = 0;
  for (const eval::MatcherEval& m : report.matchers) {
    if (!m.error.empty()) {
      say("   %s failed: %s\n", m.name.c_str(), m.error.c_str());
      matched = false;
      continue;
    }
    (m.name == "adaptive" ? adaptive_ms : kdtree_ms) = m.ms_per_match;
    summary["matchers"][m.name] = {{"rank1", m.all.rank1},
                                   {"hits", m.all.hits},
                                   {"probes", m.all.probes},
                                   {"eer", m.verify.eer},
                                   {"ms_per_match", m.ms_per_match}};
    say("   %-9s EER %.1f %%, FNMR at FMR 1 %% %.1f %%, %.3f ms a match\n", m.name.c_str(),
        100 * m.verify.eer, 100 * m.verify.fnmr_at_fmr_1e2, m.ms_per_match);
  }
  if (adaptive_ms > 0 && kdtree_ms > 0) {
    say("   speed: adaptive is %.1fx kdtree (same pairs, same ICP settings)\n",
        kdtree_ms / adaptive_ms);
  }
  say("   %zu of %zu gallery scans enrolled, %zu of %zu probes without landmarks "
      "(misses; the profiles)\n",
      report.gallery_subjects.size(), report.gallery_scans, report.failed_to_acquire,
      report.probes.size());
  say("   report: %s (%zu files%s%s)\n", (out / "report" / "report.md").string().c_str(),
      written.files.size(), written.plot_error.empty() ? "" : "; ", written.plot_error.c_str());
  summary["report"] = (out / "report" / "report.md").string();
  summary["failed_to_acquire"] = report.failed_to_acquire;
  return matched;
}

// The closing hint: what to look at and which commands to try on the demo's gallery `db`.
void demo_print_next_steps(const std::filesystem::path& dataset, const std::filesystem::path& db) {
  say("demo done: look at the PNGs above and the report; manifest at %s; try\n  mpuface "
      "gallery list --gallery %s\n  mpuface identify --gallery %s %s\n"
      "or serve the gallery over HTTP (the README's \"Service\" section) and ask it:\n"
      "  mpuface serve --gallery %s --listen 127.0.0.1:8080 &\n"
      "  curl -s -H 'Content-Type: application/ply' --data-binary @%s "
      "'http://127.0.0.1:8080/v1/identify?k=3'\n",
      (dataset / "manifest.csv").string().c_str(), db.string().c_str(), db.string().c_str(),
      (dataset / "cara1_sonrisa.ply").string().c_str(), db.string().c_str(),
      (dataset / "cara1_sonrisa.ply").string().c_str());
}

int run_demo(const DemoOptions& o, const GlobalOptions& global) {
  g_text = o.json ? stderr : stdout;
  const synth::SynthSettings& s = o.synth;
  nlohmann::json summary = {{"matchers", nlohmann::json::object()}};
  const cl::SelfTestResult st = demo_devices(global);
  const std::filesystem::path dataset = s.out / "dataset";
  const synth::SynthReport r = demo_dataset(s, dataset);
  demo_stats_and_renders(r, dataset, s.out);
  demo_landmarks(dataset);
  const std::filesystem::path cache_dir = s.out / "report" / "cache";
  const bool matched = demo_evaluation(dataset, s.out, cache_dir, global, summary);
  // 7: the gallery the evaluation enrolled, in its cache.
  const std::filesystem::path db = cache_dir / "eval_gallery.db";
  const CheckReport check = GalleryStore::open(db, false).check();
  say("== 7. gallery check: %s\n", check.ok() ? "OK" : check.problems.front().c_str());
  demo_print_next_steps(dataset, db);
  const bool ok = st.pass && check.ok() && matched;
  if (o.json) {
    summary["ok"] = ok;
    summary["self_test"] = st.pass;
    summary["dataset"] = {{"path", dataset.string()}, {"scans", r.scans}};
    summary["gallery"] = {{"path", db.string()}, {"ok", check.ok()}};
    std::printf("%s\n", summary.dump(2).c_str());
  }
  return ok ? 0 : 1;
}

}  // namespace

void add_demo_command(CLI::App& app, const GlobalOptions& global, Handler& handler) {
  auto* cmd = app.add_subcommand("demo", "Run the whole pipeline on the built-in face model");
  auto o = std::make_shared<DemoOptions>();
  o->synth.subjects = 30;
  o->synth.out = "out/demo";
  cmd->add_option("--subjects", o->synth.subjects, "Synthetic subjects")->capture_default_str();
  cmd->add_option("--seed", o->synth.seed, "Random seed")->capture_default_str();
  cmd->add_option("--out", o->synth.out, "Output folder")->capture_default_str();
  cmd->add_flag("--json", o->json, "A JSON summary on stdout (the walk-through goes to stderr)");
  cmd->callback(
      [&global, &handler, o] { handler = [&global, o] { return run_demo(*o, global); }; });
}

}  // namespace mpuface::cli
