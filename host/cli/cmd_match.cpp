// mpuface match A B [--matcher NAME] [--json] [--out-aligned OUT.ply] [--png OUT.png]: one pair.
// A is the probe (prepare_probe), B the gallery scan, enrolled on the fly (build_template: MPU
// fit, landmarks, canonical upper face baked). Prints the whole MatchResult; --out-aligned writes
// the aligned probe coloured by its signed deviation from B's template (deviation_colors.hpp),
// --png renders that picture.
#include <cstdio>

#include "cli/match_cli.hpp"
#include "enroll/enroll.hpp"
#include "eval/deviation_colors.hpp"
#include "mpuface/error.hpp"
#include "mpuface/scan_io.hpp"
#include "synth/render.hpp"

namespace mpuface::cli {

namespace {

struct MatchCommandOptions {
  std::string probe, gallery, out_aligned, png;
  int width = 640;
  MatchCliOptions match;
};

void print_result(const MatchResult& r, const IcpSettings& icp, double match_ms,
                  const std::string& matcher) {
  std::printf(
      "matcher %s: %d iterations, %s, %zu inliers (%.3f of the probe), mse %.4f mm^2, "
      "|d| mean %.3f mm sd %.3f mm, score %.4f (%.1f ms)\n",
      matcher.c_str(), r.iterations, r.converged ? "converged" : "not converged", r.inliers,
      r.inlier_fraction, r.mse_mm2, r.mean_mm, r.sd_mm, r.score, match_ms);
  const Eigen::Matrix4d m = r.pose.matrix();
  std::printf("pose (probe -> template frame):\n");
  for (int i = 0; i < 4; ++i) {
    std::printf("  %10.6f %10.6f %10.6f %10.4f\n", m(i, 0), m(i, 1), m(i, 2), m(i, 3));
  }
  std::printf("deviation histogram (|d| of the inliers, %zu bins over [0, %.1f] mm):\n ",
              r.histogram.size(), icp.histogram_max_mm);
  for (const std::uint32_t c : r.histogram) std::printf(" %u", c);
  std::printf("\n");
}

int run_match(const MatchCommandOptions& o, const GlobalOptions& global) {
  const std::unique_ptr<Matcher> matcher = make_cli_matcher(o.match, global);
  const IcpSettings icp = icp_settings(o.match);
  // B first: it is the slower half and the one whose errors (no face, no landmarks) are
  // enrollment's.
  const ScanReadOptions read = scan_read_options(o.match.read);
  Clock::time_point t0 = Clock::now();
  const std::string bytes = read_file_bytes(o.gallery);
  const Scan raw = parse_scan(bytes, detect_format(o.gallery, bytes), o.gallery, read);
  const EnrollResult b = build_template(raw, o.gallery, fnv1a64(bytes));
  const double enroll_ms = ms_since(t0);
  const CliProbe a = load_probe(o.probe, read);
  const Scan& probe = a.prepared.scan;

  t0 = Clock::now();
  matcher->prepare({GalleryItem{&b.tmpl, &b.registered}});
  const MatchResult r = matcher->match(probe, 0, Eigen::Isometry3d::Identity(), icp);
  const double match_ms = ms_since(t0);

  std::string aligned_note, png_note;
  if (!o.out_aligned.empty() || !o.png.empty()) {
    const Scan coloured = colour_by_deviation(probe, r.pose, b.tmpl.grid, icp.tolerance_end_mm);
    if (!o.out_aligned.empty()) {
      write_scan(coloured, o.out_aligned);
      aligned_note = o.out_aligned;
    }
    if (!o.png.empty()) {
      synth::RenderSettings rs;
      rs.width = o.width;
      synth::Image image = synth::render_scan(coloured, {}, rs);
      const double t = icp.tolerance_end_mm;  // the colour map's range (colour_by_deviation)
      char lo[32], hi[32];
      std::snprintf(lo, sizeof lo, "-%.1f mm (behind)", t);
      std::snprintf(hi, sizeof hi, "+%.1f mm (in front)", t);
      synth::add_legend(image, {{deviation_color(-t, t), lo},
                                {deviation_color(0, t), "0 mm"},
                                {deviation_color(t, t), hi},
                                {kRejectedColor, "rejected"}});
      synth::write_png(image, o.png);
      png_note = o.png + ": " + std::to_string(image.width) + " x " + std::to_string(image.height);
    }
  }

  if (o.match.json) {
    nlohmann::json out = result_json(r, icp);
    out["probe"] = o.probe;
    out["gallery"] = o.gallery;
    out["matcher"] = matcher->name();
    out["normal"] = normal_name(icp.normal);
    out["probe_points"] = probe.points.size();
    out["quality"] = quality_json(a);                           // the probe's (A)
    out["gallery_quality"] = service::quality_json(b.quality);  // B's, as enrolled
    out["probe_ms"] = a.ms;
    out["enroll_ms"] = enroll_ms;
    out["match_ms"] = match_ms;
    if (!o.out_aligned.empty()) out["out_aligned"] = o.out_aligned;
    if (!o.png.empty()) out["png"] = o.png;
    std::printf("%s\n", out.dump(2).c_str());
    return 0;
  }
  std::printf("probe %s: %zu upper-face points (prepared in %.0f ms)\n", o.probe.c_str(),
              probe.points.size(), a.ms);
  std::printf("gallery %s: template of %zu bricks, %zu registered points (enrolled in %.0f ms)\n",
              o.gallery.c_str(), b.tmpl.grid.brick_count(), b.registered.points.size(), enroll_ms);
  print_result(r, icp, match_ms, matcher->name());
  if (!aligned_note.empty()) {
    std::printf(
        "wrote %s: the aligned probe coloured by signed deviation (blue behind the template, "
        "white on it, red in front, saturating at +-%.1f mm; grey rejected)\n",
        aligned_note.c_str(), icp.tolerance_end_mm);
  }
  if (!png_note.empty()) std::printf("wrote %s\n", png_note.c_str());
  return 0;
}

}  // namespace

void add_match_command(CLI::App& app, const GlobalOptions& global, Handler& handler) {
  auto* cmd = app.add_subcommand(
      "match",
      "Align one probe scan A to one gallery scan B (enrolled on the fly) and print the result");
  auto o = std::make_shared<MatchCommandOptions>();
  cmd->add_option("A", o->probe, "Probe scan file")->required();
  cmd->add_option("B", o->gallery, "Gallery scan file (enrolled on the fly)")->required();
  cmd->add_option("--out-aligned", o->out_aligned,
                  "Write the aligned probe, coloured by signed deviation (.ply or .wrl)");
  cmd->add_option("--png", o->png, "Render the coloured aligned probe to a PNG");
  cmd->add_option("--width", o->width, "PNG width (pixels)")
      ->check(CLI::Range(16, 8192))
      ->capture_default_str();
  add_match_cli_options(cmd, o->match);
  cmd->callback(
      [&global, &handler, o] { handler = [&global, o] { return run_match(*o, global); }; });
}

}  // namespace mpuface::cli
