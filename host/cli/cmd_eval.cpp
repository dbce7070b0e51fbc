// mpuface eval --dataset DIR --matchers LIST --out REPORT_DIR [--json] [--gallery-category C]
//   [--probes CATS] [--threads 2] [--no-plots]: the evaluation (host/eval/eval.hpp);
// this file parses options, shows progress, writes the report and prints the rank-1 table.
#include <cstdio>
#include <memory>

#include "cli/commands.hpp"
#include "cli/match_cli.hpp"
#include "cli/progress.hpp"
#include "eval/eval.hpp"
#include "eval/report.hpp"
#include "mpuface/error.hpp"

namespace mpuface::cli {

namespace {

struct EvalOptions {
  std::string dataset, matchers = "adaptive,kdtree,kdtree-centroid", probes, gallery_category,
                       sizes;
  std::filesystem::path out;
  std::filesystem::path cache;  // --cache; empty: out/cache
  int threads = 2;
  bool json = false, no_plots = false;
  eval::EvalSettings settings;
};

// The evaluation's settings: the options bound to them directly, plus the parsed lists.
eval::EvalSettings eval_settings(const EvalOptions& o, const GlobalOptions& global) {
  eval::EvalSettings s = o.settings;
  s.dataset = o.dataset;
  s.matchers = split_list(o.matchers);
  if (!o.gallery_category.empty()) {
    s.gallery_category = o.gallery_category;
    s.use_manifest_roles = false;
  }
  if (!o.probes.empty()) s.probe_categories = split_list(o.probes);
  for (const std::string& n : split_list(o.sizes)) {
    try {
      s.gallery_sizes.push_back(static_cast<std::size_t>(std::stoul(n)));
    } catch (const std::exception&) {
      throw Error(ErrorKind::kUsage, "eval: --gallery-sizes: '" + n + "' is not a count");
    }
  }
  s.threads = o.threads;
  s.device = global.device;
  s.cache_dir = o.cache.empty() ? o.out / "cache" : o.cache;
  return s;
}

// stdout: report.json, else the rank-1 table and each matcher's verification line; stderr: where
// the report went, and every matcher that failed. True when none did.
bool eval_print_summary(const EvalOptions& o, const eval::EvalReport& report,
                        const eval::WrittenReport& written) {
  if (o.json) {
    std::printf("%s\n", eval::report_json(report).c_str());
  } else {
    std::printf("%s\n", eval::rank1_table(report).c_str());
    for (const eval::MatcherEval& m : report.matchers) {
      if (!m.error.empty()) continue;
      std::printf("%-16s EER %.2f %%, FNMR at FMR 0.1 %% %.2f %%, %.3f ms a match\n",
                  m.name.c_str(), 100 * m.verify.eer, 100 * m.verify.fnmr_at_fmr_1e3,
                  m.ms_per_match);
    }
  }
  std::fprintf(stderr, "report: %s (%zu files%s%s)\n", (o.out / "report.md").string().c_str(),
               written.files.size(), written.plot_error.empty() ? "" : "; ",
               written.plot_error.c_str());
  bool ok = true;
  for (const eval::MatcherEval& m : report.matchers) {
    if (!m.error.empty()) {
      std::fprintf(stderr, "eval: matcher %s failed: %s\n", m.name.c_str(), m.error.c_str());
      ok = false;
    }
  }
  return ok;
}

int run_eval(const EvalOptions& o, const GlobalOptions& global) {
  const eval::EvalSettings s = eval_settings(o, global);
  StageProgress progress;
  const eval::EvalReport report =
      eval::run_eval(s, [&progress](const std::string& stage, std::size_t done, std::size_t total) {
        progress(stage, done, total);
      });
  const eval::WrittenReport written = eval::write_report(report, o.out, !o.no_plots);
  return eval_print_summary(o, report, written) ? 0 : 1;
}

}  // namespace

void add_eval_command(CLI::App& app, const GlobalOptions& global, Handler& handler) {
  auto* cmd = app.add_subcommand(
      "eval", "Evaluate matchers on a dataset: rank-1/CMC, ROC/DET/EER, score files, plots");
  auto o = std::make_shared<EvalOptions>();
  cmd->add_option("--dataset", o->dataset,
                  "A folder with manifest.csv (mpuface synth) or GavabDB-named scans "
                  "(cara<N>_<category>.wrl)")
      ->required();
  cmd->add_option("--matchers", o->matchers,
                  "Comma-separated matcher names (adaptive, adaptive-cpu, kdtree, "
                  "kdtree-classic, kdtree-centroid, embree-closest, embree-ray, ...)")
      ->capture_default_str();
  cmd->add_option("--out", o->out, "Report folder (report.md, report.json, plots, score files)")
      ->required();
  cmd->add_option("--gallery-category", o->gallery_category,
                  "Enroll this category (one scan a subject; comma-separated categories: one of "
                  "each, several captures a subject) and probe with the rest, even when the "
                  "manifest has roles (default: the manifest's roles, else frontal1)");
  cmd->add_option("--probes", o->probes, "Probe categories only (comma-separated; default all)");
  cmd->add_option("--distractors", o->settings.distractors,
                  "Folders whose gallery scans join the gallery as distractor identities "
                  "(repeatable; no probes from them)");
  cmd->add_option("--gallery-sizes", o->sizes,
                  "Also score rank-1 against the first N gallery templates for each N "
                  "(comma-separated, e.g. 61,1000: the scale study)");
  cmd->add_option("--classic-probe-spacing", o->settings.whole_probe_spacing_mm,
                  "kdtree-classic: spacing of its whole-face probes (mm)")
      ->check(CLI::Range(0.5, 10.0))
      ->capture_default_str();
  cmd->add_option("--classic-gallery-spacing", o->settings.whole_gallery_spacing_mm,
                  "kdtree-classic: spacing of its whole-face gallery scans (mm)")
      ->check(CLI::Range(0.5, 10.0))
      ->capture_default_str();
  cmd->add_option("--cache", o->cache,
                  "Folder of the enrolled gallery and prepared probes, reused by later runs "
                  "(default: REPORT_DIR/cache; never the dataset folder)");
  cmd->add_option("--non-mated", o->settings.non_mated_subjects,
                  "Leave this many subjects (evenly spread) out of the gallery: their probes are "
                  "non-mated searches, and the report adds open-set identification (FNIR at FPIR "
                  "1 % and 0.1 %)")
      ->check(CLI::Range(0, 100000))
      ->capture_default_str();
  cmd->add_option("--alternative-frames", o->settings.probe.max_alternatives,
                  "Other frames a probe is also matched in where its frame is uncertain, each "
                  "template keeping the best (0: the chosen frame only)")
      ->check(CLI::Range(0, 4))
      ->capture_default_str();
  cmd->add_option("--voxel", o->settings.enroll.bake.voxel_mm,
                  "Template voxel size (mm) of the gallery it enrolls")
      ->check(CLI::Range(0.25, 8.0))
      ->capture_default_str();
  add_weighting_option(cmd, o->settings.icp.weighting);
  add_normalise_option(cmd, o->settings.norm);
  cmd->add_option("--probe-norm-weight", o->settings.probe_norm.weight,
                  "Open-set decisions: the top score centred on the next candidates' with this "
                  "weight, s1 + w (s1 - mean) (0: the top score itself)")
      ->check(CLI::Range(0.0, 10.0))
      ->capture_default_str();
  cmd->add_option("--iterations", o->settings.icp.max_iterations, "ICP iterations at most")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  cmd->add_option("--threads", o->threads, "OpenMP threads of the CPU stages and matchers")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  cmd->add_flag("--no-plots", o->no_plots, "Skip the PNG plots (matplotlib)");
  cmd->add_flag("--json", o->json, "Print report.json on stdout too");
  cmd->callback(
      [&global, &handler, o] { handler = [&global, o] { return run_eval(*o, global); }; });
}

}  // namespace mpuface::cli
