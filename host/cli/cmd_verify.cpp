// mpuface verify --gallery G.db --subject ID SCAN [--threshold X] [--matcher NAME] [--json]:
// 1:1, the probe against the claimed subject's templates only; accepted when the best score
// reaches the threshold. Exit 0 accepted, kExitRejected (10) rejected.
#include <cstdio>
#include <optional>

#include "cli/match_cli.hpp"
#include "core/format.hpp"
#include "mpuface/error.hpp"

namespace mpuface::cli {

namespace {

struct VerifyOptions {
  std::string gallery, subject, scan;
  double threshold = kDefaultVerifyThreshold;
  bool threshold_given = false;  // --threshold on the command line: it wins over a calibration
  MatchCliOptions match;
};

int run_verify(const VerifyOptions& o, const GlobalOptions& global) {
  const std::unique_ptr<Matcher> matcher = make_cli_matcher(o.match, global);
  const IcpSettings icp = icp_settings(o.match);
  const LoadedGallery gallery = open_gallery(o.gallery, o.match.matcher);
  std::size_t templates = 0;
  for (const std::string& s : gallery.subjects) templates += s == o.subject ? 1 : 0;
  if (templates == 0) {  // before the probe's preparation: fail fast (verify() says the same)
    throw Error(ErrorKind::kUsage, o.gallery + ": no subject '" + o.subject + "'");
  }
  const Clock::time_point t_ident = Clock::now();
  const CliProbe probe = load_probe(o.scan, scan_read_options(o.match.read));
  Clock::time_point t0 = Clock::now();
  matcher->prepare(gallery.items());
  const double prepare_ms = ms_since(t0);
  // The threshold: --threshold, else the gallery's calibrated one (`mpuface calibrate`), else
  // the default.
  const std::optional<GalleryCalibration> calibration =
      o.threshold_given ? std::nullopt : gallery_calibration(o.gallery, matcher->name());
  const double threshold = calibration ? calibration->verify_threshold : o.threshold;
  t0 = Clock::now();
  const Verification v =
      verify(*matcher, gallery, probe.prepared.frames(), o.subject, threshold, icp);
  const double match_ms = ms_since(t0);
  const double ms = ms_since(t_ident);
  const MatchResult& r = v.best.result;
  if (o.match.json) {
    const nlohmann::json out = {{"subject", v.subject},
                                {"accepted", v.accepted},
                                {"score", r.score},
                                {"normalised_score", v.best.normalised_score},
                                {"threshold", v.threshold},
                                {"calibrated", calibration.has_value()},
                                {"template_id", v.best.template_id},
                                {"templates", templates},
                                {"frames", probe.prepared.frames().size()},
                                {"mse_mm2", r.mse_mm2},
                                {"mse", r.mse_mm2},  // deprecated alias of mse_mm2
                                {"inlier_fraction", r.inlier_fraction},
                                {"iterations", r.iterations},
                                {"converged", r.converged},
                                {"matcher", matcher->name()},
                                {"quality", quality_json(probe)},
                                {"timings_ms",
                                 {{"prepare", probe.ms},
                                  {"matcher_setup", prepare_ms},
                                  {"match", match_ms},
                                  {"verify", ms}}},
                                // deprecated aliases of timings_ms:
                                {"ms", ms},
                                {"probe_ms", probe.ms},
                                {"prepare_ms", prepare_ms},
                                {"match_ms", match_ms}};
    std::printf("%s\n", out.dump(2).c_str());
  } else {
    std::printf(
        "%s as '%s': %s (score %.4f %s threshold %.4f%s)\n", o.scan.c_str(), o.subject.c_str(),
        v.accepted ? "ACCEPTED" : "REJECTED", r.score, v.accepted ? ">=" : "<", v.threshold,
        calibration ? format(", calibrated for FMR %g", calibration->target_fmr).c_str() : "");
    std::printf(
        "best of %zu template(s): template %lld, mse %.4f mm^2, inliers %.3f, %d iterations%s\n",
        templates, static_cast<long long>(v.best.template_id), r.mse_mm2, r.inlier_fraction,
        r.iterations, r.converged ? "" : " (not converged)");
    std::printf("matcher %s: %.1f ms matching; %.0f ms in all (probe %.0f ms)\n",
                matcher->name().c_str(), match_ms, ms, probe.ms);
  }
  return v.accepted ? 0 : kExitRejected;
}

}  // namespace

void add_verify_command(CLI::App& app, const GlobalOptions& global, Handler& handler) {
  char threshold_help[1024];
  std::snprintf(threshold_help, sizeof threshold_help,
                "Accept when the best score (inlier fraction x exp(-mse / 1 mm^2)) reaches this. "
                "The default %.2f was measured on `mpuface synth --subjects 10 --seed 5` (built-in "
                "face; frontal1 enrolled, the 60 non-profile probes identified with -k 0): 1 of "
                "540 impostor pairs passes it (max 0.765) and 6 of 60 genuine pairs fail (median "
                "0.92; 3 are landmark failures scoring ~0.1 against every template); on seed 11 no "
                "impostor passes (max 0.734) and every well-registered genuine pair scores >= "
                "0.78. Without it the gallery's calibrated threshold applies where it has one "
                "(`mpuface calibrate`)",
                kDefaultVerifyThreshold);
  auto* cmd = app.add_subcommand(
      "verify",
      "Check a probe scan against one subject's templates (1:1).\n"
      "Exit status: 0 accepted, 10 rejected (errors keep their codes: 2 usage, 3 I/O, 4 bad "
      "input, 5 OpenCL, 6 no device).");
  auto o = std::make_shared<VerifyOptions>();
  cmd->add_option("--gallery", o->gallery, "Gallery database")->required();
  cmd->add_option("--subject", o->subject, "The claimed subject")->required();
  cmd->add_option("SCAN", o->scan, "Probe scan file")->required();
  CLI::Option* threshold = cmd->add_option("--threshold", o->threshold, threshold_help)
                               ->check(CLI::Range(0.0, 1.0))
                               ->capture_default_str();
  add_match_cli_options(cmd, o->match);
  cmd->callback([&global, &handler, o, threshold] {
    o->threshold_given = threshold->count() > 0;
    handler = [&global, o] { return run_verify(*o, global); };
  });
}

}  // namespace mpuface::cli
