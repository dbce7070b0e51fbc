#include "synth/dataset.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <nlohmann/json.hpp>

#include "core/clock.hpp"
#include "mpuface/error.hpp"
#include "mpuface/scan_io.hpp"
#include "synth/capture.hpp"
#include "synth/face_model.hpp"

namespace mpuface::synth {

std::optional<int> sweep_yaw_deg(const std::string& category) {
  if (category.rfind("yaw", 0) != 0 || category.size() < 4 || category.size() > 6) {
    return std::nullopt;
  }
  const std::string d = category.substr(3);
  const std::size_t digits = d.front() == '-' ? 1 : 0;
  if (d.size() == digits) return std::nullopt;
  for (std::size_t i = digits; i < d.size(); ++i) {
    if (d[i] < '0' || d[i] > '9') return std::nullopt;
  }
  if (d.size() > digits + 1 && d[digits] == '0') return std::nullopt;  // one spelling a yaw
  const int yaw = std::stoi(d);
  if (yaw < -90 || yaw > 90 || d == "-0") return std::nullopt;
  return yaw;
}

bool known_category(const std::string& category) {
  const auto is = [&](const char* c) { return category == c; };
  return std::any_of(std::begin(kCategories), std::end(kCategories), is) ||
         std::any_of(std::begin(kExtraCategories), std::end(kExtraCategories), is) ||
         sweep_yaw_deg(category).has_value();
}

namespace {

using Clock = std::chrono::steady_clock;

// The asked categories (all when none), each checked against the known ones.
std::vector<std::string> checked_categories(const SynthSettings& settings) {
  if (settings.subjects < 1 || settings.subjects > 100000) {
    throw Error(ErrorKind::kUsage, "--subjects must be between 1 and 100000");
  }
  if (settings.format != "wrl" && settings.format != "ply") {
    throw Error(ErrorKind::kUsage, "--format must be wrl or ply, not '" + settings.format + "'");
  }
  std::vector<std::string> categories = settings.categories;
  if (categories.empty()) categories.assign(std::begin(kCategories), std::end(kCategories));
  for (const std::string& c : categories) {
    if (!known_category(c)) throw Error(ErrorKind::kUsage, "unknown category '" + c + "'");
  }
  return categories;
}

// Every (subject, category) captured and written, in parallel; the manifest rows in job order.
std::vector<ManifestEntry> capture_all(const SynthSettings& settings, const FaceModel& model,
                                       const Preset& preset,
                                       const std::vector<std::string>& categories,
                                       const Progress& progress) {
  struct Job {
    int subject;
    int category;
  };
  std::vector<Job> jobs;
  for (int s = 0; s < settings.subjects; ++s) {
    for (std::size_t c = 0; c < categories.size(); ++c) jobs.push_back({s, static_cast<int>(c)});
  }
  std::vector<ManifestEntry> rows(jobs.size());
  std::vector<std::string> errors(jobs.size());
  std::size_t done = 0;
#pragma omp parallel for schedule(dynamic, 1)
  for (std::size_t j = 0; j < jobs.size(); ++j) {
    try {
      const std::string& category = categories[static_cast<std::size_t>(jobs[j].category)];
      const int subject_number = jobs[j].subject + 1;
      Capture capture = capture_scan(model, preset, settings.seed, subject_number, category);
      ManifestEntry& row = rows[j];
      row = std::move(capture.entry);
      row.subject = "cara" + std::to_string(subject_number);
      row.role = category == settings.gallery_category ? "gallery" : "probe";
      row.category = category;
      row.path = row.subject + "_" + category + "." + settings.format;
      row.points = capture.scan.points.size();
      write_scan(capture.scan, settings.out / row.path);
    } catch (const std::exception& e) {
      errors[j] = e.what();
    }
#pragma omp critical(mpuface_synth_progress)
    {
      ++done;
      if (progress) progress(done, jobs.size());
    }
  }
  for (const std::string& e : errors) {
    if (!e.empty()) throw Error(ErrorKind::kInternal, "synthesis failed: " + e);
  }
  return rows;
}

// manifest.csv and dataset.json (what made the dataset: model, seed, preset, counts).
void write_dataset_files(const SynthSettings& settings, const FaceModel& model,
                         const Preset& preset, const std::vector<std::string>& categories,
                         const SynthReport& report) {
  write_manifest(report.manifest, settings.out / "manifest.csv");
  const nlohmann::json meta = {{"generator", "mpuface synth"},
                               {"model", settings.model},
                               {"model_name", model.name},
                               {"model_vertices", model.vertex_count},
                               {"subjects", settings.subjects},
                               {"seed", settings.seed},
                               {"format", settings.format},
                               {"categories", categories},
                               {"gallery_category", settings.gallery_category},
                               {"scans", report.scans},
                               {"points_min", report.min_points},
                               {"points_max", report.max_points},
                               {"preset", preset_json(preset)}};
  write_file_bytes(settings.out / "dataset.json", meta.dump(2) + "\n");
}

}  // namespace

SynthReport generate_dataset(const SynthSettings& settings, const Progress& progress) {
  const std::vector<std::string> categories = checked_categories(settings);
  Preset preset = make_preset(settings.preset);
  if (settings.camera_frame) preset.camera_frame = true;
  for (const std::string& o : settings.preset_overrides) apply_preset_override(preset, o);
  if (preset.camera_frame && !preset.camera.perspective) {
    throw Error(ErrorKind::kUsage, "--camera-frame: preset '" + preset.name +
                                       "' has an orthographic scanner, which has no camera centre");
  }
  std::error_code ec;
  std::filesystem::create_directories(settings.out, ec);
  if (ec) throw Error(ErrorKind::kIo, settings.out.string() + ": cannot create: " + ec.message());

  SynthReport report;
  const auto t_model = Clock::now();
  const FaceModel model = subdivide(load_face_model(settings.model));
  report.model_seconds = seconds_since(t_model);
  const auto t_scan = Clock::now();
  std::vector<ManifestEntry> rows = capture_all(settings, model, preset, categories, progress);
  report.scan_seconds = seconds_since(t_scan);

  report.manifest.expression_names = model.expression_names;
  report.manifest.landmark_names.assign(std::begin(kLandmarkNames), std::end(kLandmarkNames));
  report.manifest.entries = std::move(rows);
  report.scans = report.manifest.entries.size();
  report.min_points = report.scans ? SIZE_MAX : 0;
  for (const ManifestEntry& e : report.manifest.entries) {
    report.points += e.points;
    report.min_points = std::min(report.min_points, e.points);
    report.max_points = std::max(report.max_points, e.points);
  }
  write_dataset_files(settings, model, preset, categories, report);
  return report;
}

}  // namespace mpuface::synth
