// mpuface render SCAN --out PNG [--curvature [--level L]] [--landmarks] [--truth]: a shaded
// picture of a scan or mesh. --curvature colours the cleaned scan by the HK class of the coarse
// MPU level L (the landmark detector's view), --landmarks marks the detected nose tip and inner
// eye corners, --truth the true landmarks from the manifest.csv beside a synthetic scan.
#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli/commands.hpp"
#include "cli/scan_options_cli.hpp"
#include "core/clock.hpp"
#include "enroll/enroll.hpp"
#include "face/curvature.hpp"
#include "face/landmarks.hpp"
#include "mpu/mpu_implicit.hpp"
#include "mpuface/error.hpp"
#include "mpuface/manifest.hpp"
#include "mpuface/scan_io.hpp"
#include "synth/render.hpp"

namespace mpuface::cli {

namespace {

using Clock = std::chrono::steady_clock;

constexpr Rgb kNotCovered{60, 60, 60};     // --curvature: no sample on the level's surface
constexpr Rgb kTruthNose{255, 255, 255};   // --truth: white nose tip
constexpr Rgb kTruthEye{0, 230, 230};      // --truth: cyan inner eye corners
constexpr Rgb kTruthOther{150, 150, 255};  // --truth: the other landmarks
constexpr Rgb kDetectedNose{255, 40, 40};  // --landmarks: red nose tip
constexpr Rgb kDetectedEye{40, 200, 60};   // --landmarks: green inner eye corners
constexpr float kTruthRadiusPx = 3.0f;     // smaller than the detected markers (5 px)

struct RenderOptions {
  std::string path, out;
  bool landmarks = false, truth = false, curvature = false, json = false;
  int level = LandmarkSettings{}.fine_level;
  synth::RenderSettings settings;
  ScanOptionsCli read;
};

const char* colour_name(HkClass c) {
  switch (c) {
    case HkClass::kHyperbolic:
      return "yellow";
    case HkClass::kConvexCylindrical:
      return "orange";
    case HkClass::kConvexElliptical:
      return "red";
    case HkClass::kPlanar:
      return "light grey";
    case HkClass::kConcaveCylindrical:
      return "light blue";
    case HkClass::kConcaveElliptical:
      return "dark blue";
  }
  return "?";
}

// True landmarks of a synthetic scan, from the manifest.csv beside it: white nose tip, cyan
// inner eye corners, pale blue for the others, all drawn smaller than detected landmarks.
std::vector<synth::RenderMarker> truth_markers(const std::filesystem::path& scan_path) {
  const std::filesystem::path manifest_path = scan_path.parent_path() / "manifest.csv";
  if (!std::filesystem::exists(manifest_path)) {
    throw Error(ErrorKind::kUsage, "--truth needs " + manifest_path.string() +
                                       " (scans made by mpuface synth have one)");
  }
  const Manifest manifest = read_manifest(manifest_path);
  const std::string file = scan_path.filename().string();
  for (const ManifestEntry& e : manifest.entries) {
    if (std::filesystem::path(e.path).filename() != file) continue;
    std::vector<synth::RenderMarker> markers = synth::landmark_markers(e);
    for (synth::RenderMarker& m : markers) {
      m.color = m.label == "nose_tip"                                         ? kTruthNose
                : m.label == "right_eye_inner" || m.label == "left_eye_inner" ? kTruthEye
                                                                              : kTruthOther;
      m.radius_px = kTruthRadiusPx;
    }
    return markers;
  }
  throw Error(ErrorKind::kUsage, manifest_path.string() + " has no row for " + file);
}

bool is_key_landmark(const std::string& label) {
  return label == "nose_tip" || label == "right_eye_inner" || label == "left_eye_inner";
}

// "convex_elliptical (H 0.0712 /mm, K 0.00341 /mm^2)" at the level-L surface nearest to p.
std::string hk_at(const Implicit& level, const Eigen::Vector3f& p, const HkThresholds& hk) {
  const SurfaceSample s = sample_surface(level, {p}, hk)[0];
  if (!s.ok) return "no level surface nearby";
  char buf[128];
  std::snprintf(buf, sizeof buf, "%s (H %.4f /mm, K %.5f /mm^2)", hk_class_name(s.hk), s.mean,
                s.gauss);
  return buf;
}

// Colours `clean` by the HK class of its points projected onto `level`; prints the legend.
nlohmann::json colour_by_hk(Scan& clean, const Implicit& level, int level_cap,
                            const HkThresholds& hk, std::FILE* text) {
  const auto t0 = Clock::now();
  const std::vector<SurfaceSample> samples = sample_surface(level, clean.points, hk);
  std::array<std::size_t, kHkClassCount> count{};
  std::size_t missing = 0;
  clean.colors.assign(clean.points.size(), kNotCovered);
  for (const SurfaceSample& s : samples) {
    if (!s.ok) {
      ++missing;
      continue;
    }
    ++count[static_cast<std::size_t>(s.hk)];
    clean.colors[s.source] = hk_class_colour(s.hk);
  }
  const double n = std::max<double>(1.0, static_cast<double>(samples.size()));
  std::fprintf(text,
               "curvature: level %d, eps_H %.4g /mm, eps_K %.4g /mm^2, %zu points (%.0f ms)\n",
               level_cap, hk.eps_h_per_mm, hk.eps_k_per_mm2, samples.size(), ms_since(t0));
  for (int i = 0; i < kHkClassCount; ++i) {
    const auto c = static_cast<HkClass>(i);
    std::fprintf(text, "  %-20s %-11s %5.1f %%  (%zu points)\n", hk_class_name(c), colour_name(c),
                 100.0 * static_cast<double>(count[static_cast<std::size_t>(i)]) / n,
                 count[static_cast<std::size_t>(i)]);
  }
  std::fprintf(text, "  %-20s %-11s %5.1f %%  (%zu points)\n", "not_on_level", "dark grey",
               100.0 * static_cast<double>(missing) / n, missing);
  nlohmann::json classes = nlohmann::json::object();
  for (int i = 0; i < kHkClassCount; ++i) {
    classes[hk_class_name(static_cast<HkClass>(i))] = count[static_cast<std::size_t>(i)];
  }
  classes["not_on_level"] = missing;
  return {{"level", level_cap}, {"points", samples.size()}, {"classes", std::move(classes)}};
}

void print_landmark(const char* name, const DetectedLandmark& l,
                    std::vector<synth::RenderMarker>& markers, const Rgb& colour,
                    const Implicit* level, const HkThresholds& hk, std::FILE* text) {
  if (!l.found) {
    std::fprintf(text, "  %-16s not found\n", name);
    return;
  }
  const Eigen::Vector3f p = l.position.cast<float>();
  std::fprintf(text, "  %-16s (%.2f, %.2f, %.2f) mm, confidence %.2f", name, p.x(), p.y(), p.z(),
               l.confidence);
  if (level != nullptr) std::fprintf(text, ", %s", hk_at(*level, p, hk).c_str());
  std::fprintf(text, "\n");
  markers.push_back({p, colour, name});
}

// --curvature or --landmarks: the cleaned scan and its coarse MPU fit, with their timings.
void render_fit(const Scan& scan, const RenderOptions& o, const LandmarkSettings& ls,
                std::optional<Scan>& clean, std::optional<MpuImplicit>& mpu, std::FILE* text) {
  auto t0 = Clock::now();
  clean = clean_scan(scan, o.path, FaceSettings{});
  const double clean_ms = ms_since(t0);
  MpuSettings coarse = face_mpu_settings();
  // The levels the detector uses (as locate_landmarks fits them), and --level.
  coarse.max_level = std::max({ls.fine_level, ls.eye_level, o.level});
  t0 = Clock::now();
  mpu = MpuImplicit::fit(clean->points, clean->normals, coarse);
  std::fprintf(text,
               "cleaned %zu of %zu points (%.0f ms); coarse MPU to level %d: %zu cells (%.0f ms)\n",
               clean->points.size(), scan.points.size(), clean_ms, coarse.max_level,
               mpu->stats().cells, ms_since(t0));
}

// --landmarks: detects and prints them, adding the found ones to `markers`.
void render_detected_landmarks(const MpuImplicit& mpu, const Scan& clean,
                               const LandmarkSettings& ls, const Implicit* level_ptr,
                               const HkThresholds& hk, std::vector<synth::RenderMarker>& markers,
                               std::FILE* text) {
  // A failed detection still gives the picture: the reason is printed, the exit is 0.
  LandmarkResult r;
  try {
    r = detect_landmarks(mpu, clean, ls);
  } catch (const Error& e) {
    r = LandmarkResult{};
    r.reason = e.what();
  }
  if (r.ok()) {
    std::fprintf(text, "landmarks: method %s, confidence %.2f (%.0f ms)\n",
                 landmark_method_name(r.method), r.confidence, r.ms);
    if (!r.reason.empty()) std::fprintf(text, "  note: %s\n", r.reason.c_str());
    print_landmark("nose_tip", r.nose_tip, markers, kDetectedNose, level_ptr, hk, text);
    print_landmark("right_eye_inner", r.right_eye_inner, markers, kDetectedEye, level_ptr, hk,
                   text);
    print_landmark("left_eye_inner", r.left_eye_inner, markers, kDetectedEye, level_ptr, hk, text);
  } else {
    std::fprintf(text, "landmarks: not detected: %s\n",
                 r.reason.empty() ? "no reason given" : r.reason.c_str());
  }
}

// --truth: prints the true key landmarks (with their HK class under --curvature).
void render_print_truth(const std::vector<synth::RenderMarker>& truth, const Implicit* level_ptr,
                        const HkThresholds& hk, std::FILE* text) {
  std::fprintf(text, "truth (manifest):\n");
  for (const synth::RenderMarker& m : truth) {
    if (!is_key_landmark(m.label)) continue;
    std::fprintf(text, "  %-16s (%.2f, %.2f, %.2f) mm", m.label.c_str(), m.position.x(),
                 m.position.y(), m.position.z());
    if (level_ptr != nullptr) std::fprintf(text, ", %s", hk_at(*level_ptr, m.position, hk).c_str());
    std::fprintf(text, "\n");
  }
}

int run_render(const RenderOptions& o) {
  const Scan scan = read_scan(o.path, scan_read_options(o.read));
  // The manifest is read first: a missing one fails before the (slow) fit.
  std::vector<synth::RenderMarker> truth;
  if (o.truth) truth = truth_markers(o.path);

  const LandmarkSettings ls;
  const HkThresholds& hk = o.level <= ls.coarse_level ? ls.coarse_hk : ls.fine_hk;
  std::FILE* text = o.json ? stderr : stdout;  // --json: the text goes to stderr
  std::optional<Scan> clean;
  std::optional<MpuImplicit> mpu;
  if (o.curvature || o.landmarks) render_fit(scan, o, ls, clean, mpu, text);
  std::optional<MpuLevel> level;
  nlohmann::json curvature;
  if (o.curvature) {
    level.emplace(*mpu, o.level);
    curvature = colour_by_hk(*clean, *level, o.level, hk, text);
  }
  const Implicit* level_ptr = level ? &*level : nullptr;

  std::vector<synth::RenderMarker> markers;
  if (o.landmarks) render_detected_landmarks(*mpu, *clean, ls, level_ptr, hk, markers, text);
  if (o.truth) render_print_truth(truth, level_ptr, hk, text);

  // The smaller true markers go over the detected ones, so both show where they coincide.
  markers.insert(markers.end(), truth.begin(), truth.end());
  // --curvature draws the cleaned scan (with its triangles) in the HK colours.
  const Scan& drawn = o.curvature ? *clean : scan;
  synth::Image image = synth::render_scan(drawn, markers, o.settings);
  if (o.curvature) {  // the HK classes' colours, named under the picture
    std::vector<synth::LegendEntry> legend;
    for (int i = 0; i < kHkClassCount; ++i) {
      const auto c = static_cast<HkClass>(i);
      std::string name = hk_class_name(c);
      std::replace(name.begin(), name.end(), '_', ' ');
      legend.push_back({hk_class_colour(c), name});
    }
    legend.push_back({kNotCovered, "not on the level"});
    synth::add_legend(image, legend);
  }
  synth::write_png(image, o.out);
  if (o.json) {
    nlohmann::json marks = nlohmann::json::array();
    for (const synth::RenderMarker& m : markers) {
      marks.push_back(
          {{"label", m.label}, {"position", {m.position.x(), m.position.y(), m.position.z()}}});
    }
    nlohmann::json out = {{"out", o.out},
                          {"width", image.width},
                          {"height", image.height},
                          {"markers", std::move(marks)}};
    if (o.curvature) out["curvature"] = std::move(curvature);
    std::printf("%s\n", out.dump(2).c_str());
    return 0;
  }
  std::printf("%s: %d x %d, %zu landmarks marked\n", o.out.c_str(), image.width, image.height,
              markers.size());
  return 0;
}

}  // namespace

void add_render_command(CLI::App& app, const GlobalOptions&, Handler& handler) {
  auto* cmd = app.add_subcommand("render", "Draw a shaded PNG of a scan or mesh");
  auto o = std::make_shared<RenderOptions>();
  cmd->add_option("SCAN", o->path, "Scan file")->required();
  cmd->add_option("--out", o->out, "PNG to write")->required();
  cmd->add_flag("--curvature", o->curvature,
                "Clean the scan, fit the coarse MPU and colour each point by its HK class on "
                "--level (red: convex elliptical, dark blue: concave elliptical, orange/light "
                "blue: convex/concave cylindrical, yellow: hyperbolic, grey: planar)");
  cmd->add_option("--level", o->level, "MPU level cap (octree depth) for --curvature")
      ->check(CLI::Range(1, 8))
      ->capture_default_str();
  cmd->add_flag("--landmarks", o->landmarks,
                "Detect the nose tip (red) and inner eye corners (green) and mark them");
  cmd->add_flag("--truth", o->truth,
                "Mark the true landmarks from the manifest.csv beside the scan (small; white: "
                "nose tip, cyan: inner eye corners, pale blue: others)");
  cmd->add_option("--width", o->settings.width, "Image width in pixels")
      ->check(CLI::Range(16, 8192))
      ->capture_default_str();
  cmd->add_flag("--json", o->json, "Machine-readable summary on stdout (the text goes to stderr)");
  add_scan_read_options(cmd, o->read);
  cmd->callback([&handler, o] { handler = [o] { return run_render(*o); }; });
}

}  // namespace mpuface::cli
