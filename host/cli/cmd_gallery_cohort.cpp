// mpuface gallery cohort (or mpuface calibrate) --gallery G.db [--max-subjects N]
// [--target-fmr F] [--target-fpir F] [--clear] [--json]: builds (or removes) the score
// normalisation's cohort of a gallery (gallery/enroll/cohort.hpp): one enrolled scan each of up
// to N subjects as impostor probes, and every template's score statistics against them.
// Identify and verify then report the normalised score beside the raw one, and identification
// ranks by it. The same matches calibrate the decisions (gallery/enroll/calibrate.hpp): verify's
// threshold and identify's mate / no-mate threshold.
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "cli/commands.hpp"
#include "cli/progress.hpp"
#include "enroll/cohort.hpp"
#include "store/gallery_store.hpp"

namespace mpuface::cli {

namespace {

struct CohortOptions {
  std::string gallery;
  std::size_t max_subjects = CohortSettings{}.max_subjects;
  CalibrationTargets targets;
  bool clear = false;
  bool json = false;
};

// A threshold as JSON: null where every score passes (too few impostors for the target).
nlohmann::json threshold_json(double t) {
  return std::isfinite(t) ? nlohmann::json(t) : nlohmann::json(nullptr);
}

int run_cohort(const CohortOptions& o, const GlobalOptions& global) {
  GalleryStore store = GalleryStore::open(o.gallery, false);
  if (o.clear) {
    store.clear_cohort();
    if (o.json) {
      std::printf("%s\n", nlohmann::json{{"members", 0}, {"templates", 0}}.dump(2).c_str());
    } else {
      std::printf("%s: cohort removed; scores are no longer normalised\n", o.gallery.c_str());
    }
    return 0;
  }
  CohortSettings settings;
  settings.max_subjects = o.max_subjects;
  settings.targets = o.targets;
  settings.options.device = global.device;
  std::unique_ptr<ProgressBar> bar;
  const CohortBuild b = build_cohort(store, settings, [&](std::size_t done, std::size_t total) {
    if (o.json) return;
    if (!bar) bar = std::make_unique<ProgressBar>("cohort", total);
    bar->update(done);
  });
  if (bar) bar->finish();
  const ScoreNormSettings norm;
  // A member subject's templates have the other members as impostors.
  const bool normalised = b.scale.valid() && b.members > norm.min_members;
  if (o.json) {
    const nlohmann::json out = {
        {"members", b.members},
        {"templates", b.templates},
        {"pairs", b.pairs},
        {"normalised", normalised},
        {"scale", {{"mean", b.scale.mean}, {"sd", b.scale.sd}}},
        {"min_members", norm.min_members},
        {"calibration",
         b.members == 0
             ? nlohmann::json(nullptr)
             : nlohmann::json{{"verify_threshold", threshold_json(b.calibration.verify_threshold)},
                              {"identify_threshold",
                               threshold_json(b.calibration.identify_threshold)},
                              {"target_fmr", b.calibration.target_fmr},
                              {"target_fpir", b.calibration.target_fpir},
                              {"impostor_pairs", b.calibration.impostor_pairs},
                              {"searches", b.calibration.searches},
                              {"templates", b.calibration.templates}}},
        {"seconds", b.seconds}};
    std::printf("%s\n", out.dump(2).c_str());
  } else if (b.members == 0) {
    std::printf("%s: fewer than two usable subjects, no cohort (scores stay raw)\n",
                o.gallery.c_str());
  } else {
    std::printf(
        "%s: cohort of %zu subjects, %zu templates normalised (%zu impostor matches, %.1f s); "
        "typical impostor score %.3f +- %.3f\n",
        o.gallery.c_str(), b.members, b.templates, b.pairs, b.seconds, b.scale.mean, b.scale.sd);
    const GalleryCalibration& c = b.calibration;
    std::printf(
        "calibrated: verify accepts at score >= %.4f (FMR <= %g over %zu impostor pairs); "
        "identify names a mate at decision score >= %.4f (FPIR <= %g over %zu searches with "
        "their own subject left out, %zu templates; the top normalised score centred on the "
        "next candidates')\n",
        c.verify_threshold, c.target_fmr, c.impostor_pairs, c.identify_threshold, c.target_fpir,
        c.searches, c.templates);
    if (!normalised) {
      std::printf(
          "scores stay raw until the cohort has more than %zu subjects: run this again once the "
          "gallery has them\n",
          norm.min_members);
    }
  }
  return 0;
}

}  // namespace

void add_gallery_cohort_command(CLI::App* parent, const std::string& name,
                                const GlobalOptions& global, Handler& handler) {
  auto o = std::make_shared<CohortOptions>();
  auto* cmd = parent->add_subcommand(
      name,
      "Build the score normalisation's cohort and calibrate the decisions on it: one enrolled "
      "scan each of up to N subjects as impostor probes, every template's statistics against "
      "them (identify ranks by the normalised score; each later enrollment costs one match a "
      "member), and the thresholds for a target FMR (verify) and FPIR (identify's mate / no "
      "mate), stored in the gallery");
  cmd->add_option("--gallery", o->gallery, "Gallery database (.db)")->required();
  cmd->add_option("--max-subjects", o->max_subjects, "Cohort members at most (first enrolled)")
      ->check(CLI::Range(2, 100000))
      ->capture_default_str();
  cmd->add_option("--target-fmr", o->targets.fmr,
                  "verify: impostor pairs accepted at most (the threshold's false match rate)")
      ->check(CLI::Range(1e-9, 0.5))
      ->capture_default_str();
  cmd->add_option("--target-fpir", o->targets.fpir,
                  "identify: searches of people not enrolled that name a mate, at most")
      ->check(CLI::Range(1e-9, 0.5))
      ->capture_default_str();
  cmd->add_flag("--clear", o->clear,
                "Remove the cohort and its calibration instead (scores stay raw)");
  cmd->add_flag("--json", o->json, "Machine-readable output");
  cmd->callback(
      [&global, &handler, o] { handler = [&global, o] { return run_cohort(*o, global); }; });
}

}  // namespace mpuface::cli
