// mpuface synth: a GavabDB-layout dataset of synthetic scans with known truth.
#include <cstdio>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli/commands.hpp"
#include "cli/progress.hpp"
#include "synth/dataset.hpp"

namespace mpuface::cli {

namespace {

struct SynthOptions {
  synth::SynthSettings settings;
  std::string categories;  // comma-separated; added to settings.categories
  bool json = false;
};

int run_synth(const SynthOptions& o) {
  synth::SynthSettings s = o.settings;
  std::stringstream list(o.categories);
  for (std::string c; std::getline(list, c, ',');) {
    if (!c.empty()) s.categories.push_back(c);
  }
  const std::size_t per_subject = s.categories.empty() ? 9 : s.categories.size();
  ProgressBar bar("synth", static_cast<std::size_t>(s.subjects) * per_subject);
  const synth::SynthReport r =
      synth::generate_dataset(s, [&bar](std::size_t done, std::size_t) { bar.update(done); });
  bar.finish();
  if (o.json) {
    const nlohmann::json out = {
        {"out", s.out.string()},
        {"subjects", s.subjects},
        {"scans", r.scans},
        {"points",
         {{"min", r.min_points},
          {"mean", r.scans ? r.points / r.scans : 0},
          {"max", r.max_points}}},
        {"seconds", {{"model", r.model_seconds}, {"scanning", r.scan_seconds}}}};
    std::printf("%s\n", out.dump(2).c_str());
    return 0;
  }
  std::printf("wrote %zu scans of %d subjects to %s (manifest.csv, dataset.json)\n", r.scans,
              s.subjects, s.out.string().c_str());
  std::printf("points per scan: min %zu, mean %zu, max %zu\n", r.min_points,
              r.scans ? r.points / r.scans : 0, r.max_points);
  std::printf("model load + subdivision %.2f s; scanning %.2f s (%.1f ms a scan)\n",
              r.model_seconds, r.scan_seconds,
              r.scans ? 1000.0 * r.scan_seconds / static_cast<double>(r.scans) : 0.0);
  return 0;
}

}  // namespace

void add_synth_command(CLI::App& app, const GlobalOptions&, Handler& handler) {
  auto* cmd = app.add_subcommand("synth", "Generate synthetic face scans (GavabDB layout)");
  auto o = std::make_shared<SynthOptions>();
  synth::SynthSettings& s = o->settings;
  cmd->add_option("--model", s.model, "'builtin' or an fmm-1 model directory")
      ->capture_default_str();
  cmd->add_option("--subjects", s.subjects, "Number of subjects")->capture_default_str();
  cmd->add_option("--seed", s.seed, "Random seed")->capture_default_str();
  const std::vector<std::string> presets(std::begin(synth::kPresetNames),
                                         std::end(synth::kPresetNames));
  cmd->add_option("--preset", s.preset,
                  "gavabdb, gavabdb-head, kinect, kinect2, realsense or clean (docs/sensors.md)")
      ->check(CLI::IsMember(presets))
      ->capture_default_str();
  cmd->add_option("--format", s.format, "wrl or ply")
      ->check(CLI::IsMember({"wrl", "ply"}))
      ->capture_default_str();
  cmd->add_option("--categories", o->categories,
                  "Comma-separated subset of frontal1,frontal2,arriba,abajo,sonrisa,risa,gesto,"
                  "izquierda,derecha (default: all nine), and izquierda45,derecha45 (the head "
                  "turned 45 degrees) and yaw<D> (D whole degrees in -90..90: a yaw sweep), only "
                  "when asked for");
  cmd->add_option("--gallery-category", s.gallery_category, "Category with role 'gallery'")
      ->capture_default_str();
  cmd->add_option("--set", s.preset_overrides,
                  "Override a preset number, key=value (repeatable; keys as in dataset.json's "
                  "preset, e.g. expression_strength=0.6)");
  cmd->add_flag("--camera-frame", s.camera_frame,
                "Depth cameras: write the scans and landmarks in the camera frame (mm, the camera "
                "at the origin looking along -z: the nose tip at z ~ -760)");
  cmd->add_option("--out", s.out, "Output folder")->required();
  cmd->add_flag("--json", o->json,
                "Machine-readable summary (the files: manifest.csv, dataset.json)");
  cmd->callback([&handler, o] { handler = [o] { return run_synth(*o); }; });
}

}  // namespace mpuface::cli
