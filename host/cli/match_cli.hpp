// What the identify, verify and match commands share: the matcher options, the probe as matching
// takes it (read + prepare_probe), the matcher on the chosen device, and the JSON and text of a
// MatchResult.
#pragma once

#include <chrono>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "cli/commands.hpp"
#include "cli/scan_options_cli.hpp"
#include "core/clock.hpp"
#include "face/probe.hpp"
#include "identify/identify.hpp"
#include "identify/score_norm.hpp"
#include "service/quality_json.hpp"
#include "store/gallery_store.hpp"

namespace mpuface::cli {

// Exit status of `mpuface verify` for a probe that was matched and rejected: a result, not an
// error, so it lies outside the error codes of mpuface::exit_code (2-6, 70) and CLI11's (1xx).
inline constexpr int kExitRejected = 10;
// Exit status of `mpuface identify` when its top candidate does not reach the decision
// threshold: nobody in the gallery is named (open-set identification).
inline constexpr int kExitNoMate = 11;

using Clock = std::chrono::steady_clock;

struct MatchCliOptions {
  std::string matcher = "adaptive";  // make_matcher name
  std::string normal;                // "gradient" | "probe"; empty = IcpSettings' default
  HeightWeighting weighting;         // --weighting
  bool json = false;
  ScanOptionsCli read;  // how the scans are read
};

// --matcher, --normal, --json and the scan-reading options (add_scan_read_options).
void add_match_cli_options(CLI::App* cmd, MatchCliOptions& o);
IcpSettings icp_settings(const MatchCliOptions& o);
// --weighting off|score|full: the matchers' height weighting (registration/icp.hpp), into `w`.
void add_weighting_option(CLI::App* cmd, HeightWeighting& w);
// --normalise znorm|none and --normalise-weight A: score normalisation against the gallery's
// cohort (identify/score_norm.hpp), into `n`.
void add_normalise_option(CLI::App* cmd, ScoreNormSettings& n);
const char* normal_name(CorrespondenceNormal n);
// make_matcher(o.matcher) on the global --device.
std::unique_ptr<Matcher> make_cli_matcher(const MatchCliOptions& o, const GlobalOptions& global);

// read_scan + prepare_probe; `ms` covers both.
struct CliProbe {
  PreparedProbe prepared;
  double ms = 0;
};
CliProbe load_probe(const std::string& path, const ScanReadOptions& read);

// The probe's "quality" object (service/quality_json.hpp).
inline nlohmann::json quality_json(const CliProbe& probe) {
  return service::quality_json(acquisition_quality(probe.prepared));
}

// The gallery for a matcher: templates, and the registered scans when the matcher needs them.
// Error(kIo) for a missing file, Error(kUsage) for a file that is not a gallery (GalleryStore).
LoadedGallery open_gallery(const std::string& path, const std::string& matcher);
// The gallery with `matcher` prepared for it (load_ms: reading the store, setup_ms: preparing).
// A matcher that streams templates (the OpenCL one; Matcher::prepare_streamed) gets them from
// the store one at a time, and the gallery then holds none (`templates` empty): the process
// never holds every template's host copy beside the device arena.
struct PreparedGallery {
  LoadedGallery gallery;
  double load_ms = 0, setup_ms = 0;
};
PreparedGallery open_prepared_gallery(const std::string& path, Matcher& matcher,
                                      const std::string& matcher_name);
// matcher.prepare_streamed with item i read from files[file_of[i]] as template ids[i].
void prepare_from_stores(Matcher& matcher, const std::vector<std::string>& files,
                         const std::vector<std::size_t>& file_of,
                         const std::vector<std::int64_t>& ids);
// On stderr, when the gallery holds `older` templates of an older template format: how many,
// and the `gallery upgrade` that rewrites them.
void note_older_templates(const GalleryStore& store, std::size_t older);

// The gallery's calibrated decision thresholds (`mpuface calibrate`) where they were measured
// with `matcher`'s family (the adaptive matcher and its CPU oracle are one); else nullopt, and
// the uncalibrated default applies (kDefaultVerifyThreshold, for both decisions).
std::optional<GalleryCalibration> gallery_calibration(const std::string& path,
                                                      const std::string& matcher);

// pose: the 4x4 matrix row by row.
nlohmann::json pose_json(const Eigen::Isometry3d& pose);
// Every field of a MatchResult: pose, iterations, converged, inliers, inlier_fraction, mse,
// mean, sd, histogram (and its range), score.
nlohmann::json result_json(const MatchResult& r, const IcpSettings& icp);

}  // namespace mpuface::cli
