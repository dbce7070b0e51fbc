// mpuface gallery cohort --gallery G.db [--max-subjects N] [--clear] [--json]: builds (or
// removes) the score normalisation's cohort of a gallery (gallery/enroll/cohort.hpp): one
// enrolled scan each of up to N subjects as impostor probes, and every template's score
// statistics against them. Identify and verify then report the normalised score beside the raw
// one, and identification ranks by it.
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
  bool clear = false;
  bool json = false;
};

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
    const nlohmann::json out = {{"members", b.members},
                                {"templates", b.templates},
                                {"pairs", b.pairs},
                                {"normalised", normalised},
                                {"scale", {{"mean", b.scale.mean}, {"sd", b.scale.sd}}},
                                {"min_members", norm.min_members},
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

void add_gallery_cohort_command(CLI::App* gallery, const GlobalOptions& global, Handler& handler) {
  auto o = std::make_shared<CohortOptions>();
  auto* cmd = gallery->add_subcommand(
      "cohort",
      "Build the score normalisation's cohort: one enrolled scan each of up to N subjects as "
      "impostor probes, every template's statistics against them (identify ranks by the "
      "normalised score; each later enrollment costs one match a member)");
  cmd->add_option("--gallery", o->gallery, "Gallery database (.db)")->required();
  cmd->add_option("--max-subjects", o->max_subjects, "Cohort members at most (first enrolled)")
      ->check(CLI::Range(2, 100000))
      ->capture_default_str();
  cmd->add_flag("--clear", o->clear, "Remove the cohort instead (scores stay raw)");
  cmd->add_flag("--json", o->json, "Machine-readable output");
  cmd->callback(
      [&global, &handler, o] { handler = [&global, o] { return run_cohort(*o, global); }; });
}

}  // namespace mpuface::cli
