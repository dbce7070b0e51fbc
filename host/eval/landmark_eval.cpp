#include "eval/landmark_eval.hpp"

#include "face/prepare_face.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>

#include "core/clock.hpp"
#include "mpuface/error.hpp"
#include "mpuface/scan_io.hpp"

namespace mpuface {

namespace {

using Clock = std::chrono::steady_clock;

// One scan: its record, or the read error that stops the whole evaluation (a missing or corrupt
// file is a broken dataset, not a detection failure). Exceptions must not leave the OpenMP region.
struct Outcome {
  ScanLandmarkRecord record;
  std::optional<Error> read_error;
};

Outcome evaluate_one(const ManifestEntry& e, const std::filesystem::path& folder,
                     const LandmarkEvalSettings& s) {
  Outcome out;
  const std::filesystem::path path = folder / e.path;
  Scan scan;
  try {
    scan = read_scan(path);
  } catch (const Error& err) {
    out.read_error = err;
    return out;
  }
  const auto t0 = Clock::now();
  LandmarkResult result;
  std::string rejected;
  try {
    // The whole preparation that probes get (prepare_face): the sensor measured, the face
    // located, cleaned, the landmarks found and their frame checked against the mean face.
    FaceSettings face = s.face;
    face.landmarks = s.landmarks;
    result = prepare_face(scan, path.string(), face).landmarks;
  } catch (const Error& err) {
    // An unusable scan (too few points, a fit that cannot start) is a detection failure.
    result = {};
    rejected = err.what();
  }
  out.record = score_landmarks(e, result, s.gross_mm);
  out.record.ms = ms_since(t0);
  if (!rejected.empty()) out.record.reason = rejected;
  return out;
}

std::vector<std::size_t> selected_rows(const Manifest& m, const LandmarkEvalSettings& s,
                                       const std::filesystem::path& manifest_path) {
  std::vector<std::size_t> rows;
  for (std::size_t i = 0; i < m.entries.size(); ++i) {
    const std::string& c = m.entries[i].category;
    if (s.categories.empty() ||
        std::find(s.categories.begin(), s.categories.end(), c) != s.categories.end()) {
      rows.push_back(i);
    }
  }
  for (const std::string& c : s.categories) {
    const bool any = std::any_of(rows.begin(), rows.end(),
                                 [&](std::size_t i) { return m.entries[i].category == c; });
    if (!any) {
      throw Error(ErrorKind::kUsage,
                  manifest_path.string() + " has no rows with category '" + c + "'");
    }
  }
  if (rows.empty()) throw Error(ErrorKind::kUsage, manifest_path.string() + " has no rows");
  return rows;
}

ErrorStats error_stats(std::vector<double> errors) {
  ErrorStats st;
  st.count = errors.size();
  st.max_mm = errors.empty() ? std::numeric_limits<double>::quiet_NaN()
                             : *std::max_element(errors.begin(), errors.end());
  st.median_mm = percentile(errors, 50.0);
  st.p95_mm = percentile(std::move(errors), 95.0);
  return st;
}

}  // namespace

std::filesystem::path resolve_manifest(const std::filesystem::path& dataset) {
  std::error_code ec;
  if (std::filesystem::is_directory(dataset, ec)) return dataset / "manifest.csv";
  return dataset;
}

double percentile(std::vector<double> values, double percent) {
  if (values.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(values.begin(), values.end());
  const double rank =
      std::clamp(percent, 0.0, 100.0) / 100.0 * static_cast<double>(values.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(rank));
  const std::size_t hi = std::min(lo + 1, values.size() - 1);
  const double f = rank - static_cast<double>(lo);
  return values[lo] + f * (values[hi] - values[lo]);
}

ScanLandmarkRecord score_landmarks(const ManifestEntry& truth, const LandmarkResult& detected,
                                   float gross_mm) {
  ScanLandmarkRecord r;
  r.path = truth.path;
  r.subject = truth.subject;
  r.category = truth.category;
  r.method = detected.method;
  r.confidence = detected.confidence;
  r.reason = detected.reason;
  r.gross = !detected.ok();
  const std::array<const DetectedLandmark*, 3> found = {
      &detected.nose_tip, &detected.right_eye_inner, &detected.left_eye_inner};
  for (std::size_t k = 0; k < kEvalLandmarks.size(); ++k) {
    const auto it = truth.landmarks.find(kEvalLandmarks[k]);
    if (!detected.ok() || !found[k]->found || it == truth.landmarks.end() || !it->second) continue;
    const double err = (found[k]->position - it->second->cast<double>()).norm();
    r.error_mm[k] = err;
    if (!(err <= gross_mm)) r.gross = true;
  }
  return r;
}

CategoryLandmarkStats summarize_landmarks(const std::string& category,
                                          const std::vector<const ScanLandmarkRecord*>& scans) {
  CategoryLandmarkStats st;
  st.category = category;
  st.scans = scans.size();
  std::array<std::vector<double>, 3> errors;
  double ms = 0;
  for (const ScanLandmarkRecord* r : scans) {
    st.gross_failures += r->gross ? 1 : 0;
    st.fallbacks += r->method == LandmarkMethod::kFallback ? 1 : 0;
    st.failed += r->method == LandmarkMethod::kNone ? 1 : 0;
    ms += r->ms;
    for (std::size_t k = 0; k < errors.size(); ++k) {
      if (r->error_mm[k]) errors[k].push_back(*r->error_mm[k]);
    }
  }
  if (st.scans) {
    st.gross_failure_rate = static_cast<double>(st.gross_failures) / static_cast<double>(st.scans);
    st.ms_per_scan = ms / static_cast<double>(st.scans);
  }
  for (std::size_t k = 0; k < errors.size(); ++k) st.landmarks[k] = error_stats(errors[k]);
  return st;
}

LandmarkEvalReport evaluate_landmarks(const std::filesystem::path& manifest_path,
                                      const LandmarkEvalSettings& settings,
                                      const LandmarkEvalProgress& progress) {
  const auto t0 = Clock::now();
  const Manifest manifest = read_manifest(manifest_path);
  const std::vector<std::size_t> rows = selected_rows(manifest, settings, manifest_path);
  const std::filesystem::path folder = manifest_path.parent_path();
  const int threads = settings.threads > 0 ? settings.threads : omp_get_max_threads();

  std::vector<Outcome> outcomes(rows.size());
  std::size_t done = 0;
  if (progress) progress(0, rows.size());  // the total, before the first (slow) scan
  const auto n = static_cast<std::ptrdiff_t>(rows.size());
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    const auto u = static_cast<std::size_t>(i);
    outcomes[u] = evaluate_one(manifest.entries[rows[u]], folder, settings);
#pragma omp critical(mpuface_landmark_eval_progress)
    {
      ++done;
      if (progress) progress(done, rows.size());
    }
  }

  LandmarkEvalReport report;
  report.manifest = manifest_path;
  for (Outcome& o : outcomes) {
    if (o.read_error) throw *o.read_error;  // the first in manifest order, whatever the threads did
    report.scans.push_back(std::move(o.record));
  }
  std::vector<std::string> order;
  std::map<std::string, std::vector<const ScanLandmarkRecord*>> by_category;
  std::vector<const ScanLandmarkRecord*> everything;
  for (const ScanLandmarkRecord& r : report.scans) {
    auto& list = by_category[r.category];
    if (list.empty()) order.push_back(r.category);
    list.push_back(&r);
    everything.push_back(&r);
  }
  for (const std::string& c : order) {
    report.categories.push_back(summarize_landmarks(c, by_category[c]));
  }
  report.all = summarize_landmarks("all", everything);
  report.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  return report;
}

}  // namespace mpuface
