#include "cli/match_cli.hpp"

#include <cstdio>
#include <memory>
#include <mutex>

#include "bake/template.hpp"
#include "match/matchers.hpp"
#include "mpuface/error.hpp"
#include "mpuface/scan_io.hpp"
#include "store/gallery_load.hpp"

namespace mpuface::cli {

void add_match_cli_options(CLI::App* cmd, MatchCliOptions& o) {
  std::string names;
  for (const std::string& n : matcher_names()) names += (names.empty() ? "" : ", ") + n;
  cmd->add_option("--matcher", o.matcher, "Matcher: " + names)->capture_default_str();
  cmd->add_option("--normal", o.normal,
                  std::string("Correspondence normal n in y = p - f(p) n (adaptive matchers): "
                              "gradient (the template's) or probe (the paper's) [default: ") +
                      normal_name(IcpSettings{}.normal) + "]")
      ->check(CLI::IsMember({"gradient", "probe"}));
  add_weighting_option(cmd, o.weighting);
  cmd->add_flag("--json", o.json, "Machine-readable output");
  add_scan_read_options(cmd, o.read);
}

void add_weighting_option(CLI::App* cmd, HeightWeighting& w) {
  cmd->add_option_function<std::string>(
         "--weighting", [&w](const std::string& name) { w = weighting_from_name(name, w); },
         std::string("Height weighting of the probe points (adaptive, kdtree, embree matchers): "
                     "off, score (the score only) or full (score and alignment) [default: ") +
             weighting_name(HeightWeighting{}) + "]")
      ->check(CLI::IsMember({"off", "score", "full"}));
}

void add_normalise_option(CLI::App* cmd, ScoreNormSettings& n) {
  cmd->add_option_function<std::string>(
         "--normalise", [&n](const std::string& name) { n.enabled = name == "znorm"; },
         "Score normalisation of the adaptive matchers: znorm (Z-norm against the cohort, "
         "blended with the raw score) or none [default: znorm]")
      ->check(CLI::IsMember({"znorm", "none"}));
  cmd->add_option("--normalise-weight", n.weight,
                  "Share of the Z-score in the normalised score (0 = raw, 1 = pure Z-norm)")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
}

const char* normal_name(CorrespondenceNormal n) {
  return n == CorrespondenceNormal::kProbeNormal ? "probe" : "gradient";
}

IcpSettings icp_settings(const MatchCliOptions& o) {
  IcpSettings s;
  if (o.normal == "gradient") s.normal = CorrespondenceNormal::kSdfGradient;
  if (o.normal == "probe") s.normal = CorrespondenceNormal::kProbeNormal;
  s.weighting = o.weighting;
  return s;
}

std::unique_ptr<Matcher> make_cli_matcher(const MatchCliOptions& o, const GlobalOptions& global) {
  if (matcher_raw_scans(o.matcher)) {
    throw Error(ErrorKind::kUsage, "matcher '" + o.matcher +
                                       "' takes raw captures, not prepared probes and enrolled "
                                       "templates: run it with `mpuface eval` or `mpuface bench`");
  }
  MatcherOptions m;
  m.device = global.device;
  return make_matcher(o.matcher, m);
}

CliProbe load_probe(const std::string& path, const ScanReadOptions& read) {
  const Clock::time_point t0 = Clock::now();
  CliProbe p;
  p.prepared = prepare_probe(read_scan(path, read), path);
  p.ms = ms_since(t0);
  return p;
}

LoadedGallery open_gallery(const std::string& path, const std::string& matcher) {
  const GalleryStore store = GalleryStore::open(path, false);
  LoadedGallery g = load_gallery(store, matcher_needs_scans(matcher));
  note_older_templates(store, g.older_templates);
  return g;
}

void prepare_from_stores(Matcher& matcher, const std::vector<std::string>& files,
                         const std::vector<std::size_t>& file_of,
                         const std::vector<std::int64_t>& ids) {
  // The matcher reads from several threads; a store (one SQLite connection) serves one at a
  // time: a connection a thread and a file, opened as needed, handed back after each template.
  std::mutex mutex;
  std::vector<std::vector<std::unique_ptr<GalleryStore>>> idle(files.size());
  matcher.prepare_streamed(ids.size(), [&](std::size_t i) {
    const std::size_t f = file_of.at(i);
    std::unique_ptr<GalleryStore> mine;
    {
      std::lock_guard<std::mutex> lock(mutex);
      if (!idle[f].empty()) {
        mine = std::move(idle[f].back());
        idle[f].pop_back();
      }
    }
    if (!mine) mine = std::make_unique<GalleryStore>(GalleryStore::open(files[f], false));
    Template t = mine->load_template(ids[i]);
    std::lock_guard<std::mutex> lock(mutex);
    idle[f].push_back(std::move(mine));
    return t;
  });
}

PreparedGallery open_prepared_gallery(const std::string& path, Matcher& matcher,
                                      const std::string& matcher_name) {
  PreparedGallery out;
  Clock::time_point t0 = Clock::now();
  const GalleryStore store = GalleryStore::open(path, false);
  const bool scans = matcher_needs_scans(matcher_name);
  const bool stream = matcher.streams_templates() && !scans;
  out.gallery = stream ? load_gallery_index(store) : load_gallery(store, scans);
  note_older_templates(store, out.gallery.older_templates);
  out.load_ms = ms_since(t0);
  t0 = Clock::now();
  if (stream) {
    prepare_from_stores(matcher, {path}, std::vector<std::size_t>(out.gallery.size(), 0),
                        out.gallery.template_ids);
  } else {
    matcher.prepare(out.gallery.items());
  }
  out.setup_ms = ms_since(t0);
  return out;
}

void note_older_templates(const GalleryStore& store, std::size_t older) {
  if (older == 0) return;
  std::fprintf(stderr,
               "note: %s: %zu templates are in an older template format; they are converted "
               "(exactly) every time the gallery is opened. `mpuface gallery upgrade --gallery "
               "%s` stores them in format %u once.\n",
               store.path().c_str(), older, store.path().c_str(), kTemplateFormatVersion);
}

std::optional<GalleryCalibration> gallery_calibration(const std::string& path,
                                                      const std::string& matcher) {
  std::optional<GalleryCalibration> c = GalleryStore::open(path, false).calibration();
  if (c && !norms_apply(matcher, c->matcher)) return std::nullopt;
  return c;
}

nlohmann::json pose_json(const Eigen::Isometry3d& pose) {
  const Eigen::Matrix4d m = pose.matrix();
  nlohmann::json rows = nlohmann::json::array();
  for (int i = 0; i < 4; ++i) rows.push_back({m(i, 0), m(i, 1), m(i, 2), m(i, 3)});
  return rows;
}

nlohmann::json result_json(const MatchResult& r, const IcpSettings& icp) {
  return {{"pose", pose_json(r.pose)},
          {"iterations", r.iterations},
          {"converged", r.converged},
          {"inliers", r.inliers},
          {"inlier_fraction", r.inlier_fraction},
          {"mse_mm2", r.mse_mm2},
          {"mean_mm", r.mean_mm},
          {"sd_mm", r.sd_mm},
          // deprecated aliases of mse_mm2, mean_mm and sd_mm:
          {"mse", r.mse_mm2},
          {"mean", r.mean_mm},
          {"sd", r.sd_mm},
          {"histogram", r.histogram},
          {"histogram_max_mm", icp.histogram_max_mm},
          {"tolerance_mm", icp.tolerance_end_mm},
          {"weighting", weighting_name(icp.weighting)},
          {"weighted_fraction", r.weighted_fraction},
          {"weighted_mse_mm2", r.weighted_mse_mm2},
          {"score", r.score}};
}

}  // namespace mpuface::cli
