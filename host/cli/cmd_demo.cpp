// mpuface demo: the longest end-to-end pipeline that exists, on the built-in model with no data
// files: device self-test, a synthetic GavabDB-layout dataset, its statistics and renders,
// landmark detection against its truth, enrollment of its gallery scans into a SQLite gallery,
// identification of probes of the enrolled subjects against it.
#include <cstdio>
#include <optional>

#include "cl/devices.hpp"
#include "cl/selftest.hpp"
#include "cli/commands.hpp"
#include "cli/match_cli.hpp"
#include "cli/progress.hpp"
#include "enroll/enroll_batch.hpp"
#include "geometry/scan_stats.hpp"
#include "landmarks/landmark_eval.hpp"
#include "mpuface/scan_io.hpp"
#include "synth/dataset.hpp"
#include "synth/render.hpp"

namespace mpuface::cli {

void add_demo_command(CLI::App& app, const GlobalOptions& global, Handler& handler) {
  auto* cmd = app.add_subcommand("demo", "Run the whole pipeline on the built-in face model");
  auto s = std::make_shared<synth::SynthSettings>();
  s->subjects = 10;
  s->out = "out/demo";
  cmd->add_option("--subjects", s->subjects, "Synthetic subjects")->capture_default_str();
  cmd->add_option("--seed", s->seed, "Random seed")->capture_default_str();
  cmd->add_option("--out", s->out, "Output folder")->capture_default_str();
  cmd->callback([&global, &handler, s] {
    handler = [&global, s] {
      std::printf("== 1. OpenCL devices\n");
      const auto devices = cl::list_devices();
      const cl::DeviceInfo chosen = cl::select_device(devices, global.device);
      const cl::SelfTestResult st = cl::run_selftest(chosen);
      std::printf("   [%d] %s / %s: self-test %s (%.2f ms)\n", chosen.index,
                  chosen.platform.c_str(), chosen.name.c_str(), st.pass ? "PASS" : "FAIL", st.ms);

      std::printf(
          "== 2. synthetic dataset: %d subjects x 9 GavabDB captures, built-in model, "
          "%s preset\n",
          s->subjects, s->preset.c_str());
      const std::filesystem::path dataset = s->out / "dataset";
      synth::SynthSettings settings = *s;
      settings.out = dataset;
      ProgressBar bar("   synth", static_cast<std::size_t>(s->subjects) * 9);
      const synth::SynthReport r = synth::generate_dataset(
          settings, [&bar](std::size_t done, std::size_t) { bar.update(done); });
      bar.finish();
      std::printf("   %zu scans in %.1f s (%.0f ms a scan), %zu-%zu points, in %s\n", r.scans,
                  r.model_seconds + r.scan_seconds,
                  1000.0 * r.scan_seconds / static_cast<double>(r.scans), r.min_points,
                  r.max_points, dataset.string().c_str());

      std::printf("== 3. scan statistics (cara1_frontal1)\n");
      const ManifestEntry& first = r.manifest.entries.front();
      const ScanStats stats = compute_stats(read_scan(dataset / first.path));
      std::printf("   %zu points, %zu triangles, spacing %.2f mm, %zu boundary loops\n",
                  stats.points, stats.triangles, stats.spacing_mm, stats.boundary_loops);

      std::printf("== 4. renders with the true landmarks\n");
      for (const ManifestEntry& e : r.manifest.entries) {
        if (e.subject != "cara1") continue;
        const std::filesystem::path png = s->out / (e.subject + "_" + e.category + ".png");
        synth::write_png(
            synth::render_scan(read_scan(dataset / e.path), synth::landmark_markers(e)), png);
        std::printf("   %s\n", png.string().c_str());
      }
      std::printf("== 5. landmarks (HK curvature on coarse MPU levels) against the truth\n");
      LandmarkEvalSettings ls;
      ls.categories = {"frontal1", "arriba", "sonrisa"};  // neutral, pose, expression
      std::optional<ProgressBar> lm_bar;                  // the total is known at the first call
      const LandmarkEvalReport lr = evaluate_landmarks(dataset / "manifest.csv", ls,
                                                       [&](std::size_t done, std::size_t total) {
                                                         if (!lm_bar)
                                                           lm_bar.emplace("   landmarks", total);
                                                         lm_bar->update(done);
                                                       });
      if (lm_bar) lm_bar->finish();
      std::printf(
          "   %zu scans, %.0f ms a scan: nose tip median %.1f mm, inner eye corners %.1f / %.1f "
          "mm\n   (the built-in face's eye-corner vertex lies ~9 mm from its socket pit; see "
          "docs/benchmarks.md), %zu without landmarks\n",
          lr.all.scans, lr.all.ms_per_scan, lr.all.landmarks[0].median_mm,
          lr.all.landmarks[1].median_mm, lr.all.landmarks[2].median_mm, lr.all.failed);
      std::printf("== 6. enrollment: MPU implicit, landmarks, canonical upper face baked\n");
      const std::filesystem::path db = s->out / "gallery.db";
      for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(db.string() + suffix);
      GalleryStore store = GalleryStore::open(db, true);
      const auto jobs = manifest_jobs(dataset / "manifest.csv", "gallery");
      ProgressBar enroll_bar("   enroll", jobs.size());
      const EnrollBatchReport er = enroll_batch(store, jobs, EnrollSettings{},
                                                [&](std::size_t done) { enroll_bar.update(done); });
      enroll_bar.finish();
      std::size_t bytes = 0;
      for (const EnrolledTemplate& t : er.enrolled) bytes += t.bytes;
      const double n = er.enrolled.empty() ? 1.0 : static_cast<double>(er.enrolled.size());
      std::printf(
          "   %zu templates (%zu rejected) in %.1f s into %s: %.0f KB a template, MPU fit "
          "%.0f ms, bake %.0f ms a scan\n",
          er.enrolled.size(), er.rejected.size(), er.seconds, db.string().c_str(),
          static_cast<double>(bytes) / n / 1024.0, er.total.fit_ms / n, er.total.bake_ms / n);
      const CheckReport check = store.check();
      std::printf("   gallery check: %s\n", check.ok() ? "OK" : check.problems.front().c_str());
      std::printf("== 7. identification: frontal2 and sonrisa of each enrolled subject (1:N)\n");
      const bool identified = demo_identification(dataset, store, global);
      std::printf(
          "demo done: look at the PNGs above; manifest at %s; try\n  mpuface gallery list "
          "--gallery %s\n  mpuface identify --gallery %s %s\n",
          (dataset / "manifest.csv").string().c_str(), db.string().c_str(), db.string().c_str(),
          (dataset / "cara1_sonrisa.ply").string().c_str());
      return st.pass && check.ok() && er.rejected.empty() && identified ? 0 : 1;
    };
  });
}

}  // namespace mpuface::cli
