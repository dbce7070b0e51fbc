// mpuface identify --gallery G.db SCAN [-k K] [--matcher NAME] [--normal gradient|probe] [--json]:
// the probe prepared like a gallery scan (canonical frame, upper face, 2 mm resampling) and
// matched against every template in one batch (host/identify/identify.hpp), ranked by the score
// normalised against the gallery's cohort where it has one (`mpuface gallery cohort`).
#include <cstdio>
#include <set>

#include "cli/identify_decision.hpp"
#include "cli/match_cli.hpp"
#include "core/format.hpp"
#include "mpuface/error.hpp"

namespace mpuface::cli {

namespace {

struct IdentifyOptions {
  std::string gallery, scan;
  std::size_t top_k = 10;
  MatchCliOptions match;
  ScoreNormSettings norm;
};

// What one identification measured, for its printing.
struct IdentifyRun {
  std::vector<Candidate> candidates;
  std::size_t subjects = 0;
  double load_ms = 0, prepare_ms = 0, match_ms = 0, ms = 0, total_ms = 0, per_s = 0;
  bool normalised = false;  // ranked by the cohort-normalised score
  IdentifyDecision decision;
};

void print_identify_json(const IdentifyOptions& o, const IdentifyRun& run, const CliProbe& probe,
                         const Matcher& matcher, const IcpSettings& icp, std::size_t templates) {
  // The shared vocabulary (docs/json.md): timings_ms and mse_mm2; "ms", "probe_ms",
  // "prepare_ms", "match_ms", "load_ms", "total_ms" and a candidate's "mse" are the earlier
  // names, kept as deprecated aliases.
  nlohmann::json out = {{"candidates", nlohmann::json::array()},
                        {"timings_ms",
                         {{"total", run.total_ms},
                          {"load", run.load_ms},
                          {"prepare", probe.ms},
                          {"matcher_setup", run.prepare_ms},
                          {"match", run.match_ms},
                          {"identify", run.ms}}},
                        {"ms", run.ms},
                        {"probe_ms", probe.ms},
                        {"prepare_ms", run.prepare_ms},
                        {"match_ms", run.match_ms},
                        {"load_ms", run.load_ms},
                        {"total_ms", run.total_ms},
                        {"matches", templates},
                        {"matches_per_s", run.per_s},
                        {"matcher", matcher.name()},
                        {"normal", normal_name(icp.normal)},
                        {"probe_points", probe.prepared.scan.points.size()},
                        {"frames", probe.prepared.frames().size()},
                        {"quality", quality_json(probe)},
                        {"gallery", o.gallery},
                        {"templates", templates},
                        {"subjects", run.subjects},
                        {"normalised", run.normalised},
                        {"decision", decision_json(run.decision, run.candidates)}};
  for (const Candidate& c : run.candidates) out["candidates"].push_back(candidate_json(c));
  std::printf("%s\n", out.dump(2).c_str());
}

void print_identify_table(const IdentifyOptions& o, const IdentifyRun& run, const CliProbe& probe,
                          const Matcher& matcher, std::size_t templates) {
  std::printf("gallery %s: %zu templates of %zu subjects (loaded in %.0f ms)\n", o.gallery.c_str(),
              templates, run.subjects, run.load_ms);
  std::printf("probe %s: %zu upper-face points (landmarks %s, prepared in %.0f ms)\n",
              o.scan.c_str(), probe.prepared.scan.points.size(),
              landmark_method_name(probe.prepared.landmarks.method), probe.ms);
  if (run.candidates.empty()) {
    std::printf("no candidates: the gallery is empty\n");
  } else {
    std::printf("%4s  %-16s %8s %10s %10s %8s %10s\n", "rank", "subject", "score", "normalised",
                "mse mm^2", "inliers", "iterations");
    for (const Candidate& c : run.candidates) {
      std::printf("%4zu  %-16s %8.4f %10.4f %10.4f %8.3f %10d%s\n", c.rank, c.subject.c_str(),
                  c.result.score, c.normalised_score, c.result.mse_mm2, c.result.inlier_fraction,
                  c.result.iterations, c.result.converged ? "" : " (not converged)");
    }
    if (run.normalised) {
      std::printf("ranked by the normalised score (Z-norm against the gallery's cohort)\n");
    }
    const IdentifyDecision& d = run.decision;
    std::string rule = d.calibration ? format("calibrated for FPIR %g on %zu templates",
                                              d.calibration->target_fpir, d.calibration->templates)
                                     : std::string("uncalibrated default; run `mpuface calibrate`");
    // A gallery that has grown meets more impostors a search than the threshold was set for.
    if (d.calibration && templates > 2 * d.calibration->templates) {
      rule += format("; the gallery has %zu now: run `mpuface calibrate` again", templates);
    }
    const char* what = d.calibration ? "decision score" : "normalised score";
    if (d.mate_found) {
      std::printf("decision: mate found, %s (%s %.4f >= %.4f, %s)\n",
                  run.candidates.front().subject.c_str(), what, d.score, d.threshold, rule.c_str());
    } else {
      std::printf("decision: no mate in the gallery (top %s %.4f < %.4f, %s)\n", what, d.score,
                  d.threshold, rule.c_str());
    }
  }
  std::printf(
      "matcher %s: %zu matches in %.1f ms (%.0f matches/s, prepare %.0f ms); identification %.0f "
      "ms (probe + prepare + matching)\n",
      matcher.name().c_str(), templates, run.match_ms, run.per_s, run.prepare_ms, run.ms);
}

int run_identify(const IdentifyOptions& o, const GlobalOptions& global) {
  const Clock::time_point t_total = Clock::now();
  const std::unique_ptr<Matcher> matcher = make_cli_matcher(o.match, global);
  const IcpSettings icp = icp_settings(o.match);
  IdentifyRun run;
  const PreparedGallery opened = open_prepared_gallery(o.gallery, *matcher, o.match.matcher);
  const LoadedGallery& gallery = opened.gallery;
  run.load_ms = opened.load_ms;
  run.prepare_ms = opened.setup_ms;

  const Clock::time_point t_ident = Clock::now();
  const CliProbe probe = load_probe(o.scan, scan_read_options(o.match.read));
  IdentifySettings settings;
  settings.top_k = 0;  // every subject: the decision's score reads the next candidates
  settings.icp = icp;
  settings.norm = o.norm;
  run.normalised = o.norm.enabled && !gallery.norms.empty() &&
                   norms_apply(matcher->name(), gallery.norm_matcher);
  const Clock::time_point t0 = Clock::now();
  run.candidates = identify(*matcher, gallery, probe.prepared.frames(), settings);
  run.match_ms = ms_since(t0);
  run.ms = ms_since(t_ident) + run.prepare_ms;  // the probe, the matcher's setup, the matching
  run.total_ms = ms_since(t_total);
  run.per_s = run.match_ms > 0 ? 1000.0 * static_cast<double>(gallery.size()) / run.match_ms : 0;
  run.subjects = std::set<std::string>(gallery.subjects.begin(), gallery.subjects.end()).size();
  run.decision = identify_decision(
      run.candidates, decision_calibration(o.gallery, matcher->name(), settings), settings);
  if (o.top_k > 0 && run.candidates.size() > o.top_k) run.candidates.resize(o.top_k);
  if (o.match.json) {
    print_identify_json(o, run, probe, *matcher, icp, gallery.size());
  } else {
    print_identify_table(o, run, probe, *matcher, gallery.size());
  }
  return run.decision.mate_found ? 0 : kExitNoMate;
}

}  // namespace

void add_identify_command(CLI::App& app, const GlobalOptions& global, Handler& handler) {
  auto* cmd = app.add_subcommand(
      "identify",
      "Rank the gallery's subjects against a probe scan (1:N).\n"
      "The probe is cleaned, registered by its landmarks, cut to the upper face and resampled to "
      "2 mm; every template is matched in one batch and each subject keeps its best score.\n"
      "Times: \"ms\" (JSON) is the identification after the gallery is loaded: reading and "
      "preparing the probe, preparing the matcher (kd-trees, device upload) and matching; "
      "\"match_ms\" is the matching alone, \"probe_ms\", \"prepare_ms\" and \"load_ms\" (gallery) "
      "the other parts.\n"
      "Decision: the top candidate names a mate when its normalised score reaches the gallery's "
      "calibrated threshold (`mpuface calibrate`, for a target FPIR at the gallery's size then) "
      "or, uncalibrated, the default 0.80. Exit status: 0 mate found, 11 no mate (errors keep "
      "their codes).");
  auto o = std::make_shared<IdentifyOptions>();
  cmd->add_option("--gallery", o->gallery, "Gallery database")->required();
  cmd->add_option("SCAN", o->scan, "Probe scan file")->required();
  cmd->add_option("-k,--top", o->top_k, "Candidates shown (0 = all subjects)")
      ->check(CLI::Range(0, 1000000))
      ->capture_default_str();
  add_match_cli_options(cmd, o->match);
  add_normalise_option(cmd, o->norm);
  cmd->callback(
      [&global, &handler, o] { handler = [&global, o] { return run_identify(*o, global); }; });
}

}  // namespace mpuface::cli
