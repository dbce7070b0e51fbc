// mpuface bench --dataset DIR [--matchers LIST] [--gallery-size N] [--probes CATS] [--json]
//   [--normal gradient|probe|both] [--basin] [--threads 2]: the side-by-side harness
// (host/match/side_by_side.hpp); this file parses options, shows progress and prints.
#include <cstdio>
#include <memory>
#include <sstream>

#include "cli/commands.hpp"
#include "cli/match_cli.hpp"
#include "cli/progress.hpp"
#include "eval/side_by_side.hpp"
#include "mpuface/error.hpp"

namespace mpuface::cli {
std::vector<std::string> split_list(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream list(text);
  for (std::string item; std::getline(list, item, ',');) {
    const std::size_t b = item.find_first_not_of(' ');
    const std::size_t e = item.find_last_not_of(' ');
    if (b != std::string::npos) out.push_back(item.substr(b, e - b + 1));
  }
  return out;
}

namespace {

struct BenchOptions {
  std::string dataset, matchers = "adaptive,kdtree,kdtree-centroid", probes, normal = "gradient";
  std::size_t gallery_size = 0;
  int threads = 2;
  bool json = false, basin = false;
  BenchRun run;
};

int run_bench(const BenchOptions& o, const GlobalOptions& global) {
  BenchRun run = o.run;
  run.dataset = o.dataset;
  run.side.matchers = split_list(o.matchers);
  if (!o.probes.empty()) run.probe_categories = split_list(o.probes);
  if (run.probe_categories.empty()) throw Error(ErrorKind::kUsage, "bench: --probes is empty");
  run.side.gallery_size = o.gallery_size;
  run.side.normal = o.normal == "both"    ? NormalChoice::kBoth
                    : o.normal == "probe" ? NormalChoice::kProbe
                                          : NormalChoice::kGradient;
  run.side.threads = o.threads;
  run.side.device = global.device;
  run.side.basin = o.basin;
  StageProgress progress;
  // Qualified: the library's harness (side_by_side.hpp), not this command's run_bench.
  const SideBySideReport report =
      mpuface::run_bench(run, [&progress](const std::string& stage, std::size_t done,
                                          std::size_t total) { progress(stage, done, total); });
  if (o.json) {
    std::printf("%s\n", bench_json(report).c_str());
  } else {
    std::printf("%s", bench_table(report).c_str());
  }
  return 0;
}

}  // namespace

void add_bench_command(CLI::App& app, const GlobalOptions& global, Handler& handler) {
  auto* cmd = app.add_subcommand("bench",
                                 "Side-by-side matcher harness: ms/match, ratio to kdtree, rank-1");
  auto o = std::make_shared<BenchOptions>();
  cmd->add_option("--dataset", o->dataset, "A `mpuface synth` dataset (manifest.csv)")->required();
  cmd->add_option("--matchers", o->matchers,
                  "Comma-separated matcher names (adaptive, adaptive-cpu, kdtree, embree-closest, "
                  "embree-ray, kdtree-centroid, ...; NAME[probe] pins the probe normal)")
      ->capture_default_str();
  cmd->add_option("--gallery-size", o->gallery_size,
                  "Gallery items: the first N subjects; more than the subjects repeats the "
                  "templates as copies (throughput; rank-1 over the distinct ones)");
  cmd->add_option("--probes", o->probes,
                  "Probe categories (default frontal2,arriba,abajo,sonrisa,risa,gesto)");
  cmd->add_option("--normal", o->normal, "Correspondence normal of the adaptive matchers")
      ->check(CLI::IsMember({"gradient", "probe", "both"}))
      ->capture_default_str();
  cmd->add_flag("--basin", o->basin, "Also run the convergence basin study");
  cmd->add_option("--basin-trials", o->run.side.basin_settings.trials,
                  "Basin trials per (angle, offset) cell")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  add_weighting_option(cmd, o->run.side.icp.weighting);
  cmd->add_option("--iterations", o->run.side.icp.max_iterations, "ICP iterations at most")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  cmd->add_option("--kdtree-pairs", o->run.side.kdtree_reference_pairs,
                  "Pairs the kdtree reference is timed on when kdtree is not listed")
      ->capture_default_str();
  cmd->add_option("--voxel", o->run.enroll.bake.voxel_mm, "Template voxel size (mm)")
      ->check(CLI::Range(0.25, 8.0))
      ->capture_default_str();
  cmd->add_option("--band", o->run.enroll.bake.band_mm, "Template narrow band half-width (mm)")
      ->check(CLI::Range(0.5, 32.0))
      ->capture_default_str();
  cmd->add_option("--validity", o->run.enroll.bake.validity_radius_mm,
                  "Template validity radius around the enrolled points (mm)")
      ->check(CLI::Range(0.5, 32.0))
      ->capture_default_str();
  cmd->add_option("--threads", o->threads, "OpenMP threads of the CPU matchers")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  cmd->add_flag("--json", o->json, "Machine-readable report on stdout");
  cmd->callback(
      [&global, &handler, o] { handler = [&global, o] { return run_bench(*o, global); }; });
}

}  // namespace mpuface::cli
