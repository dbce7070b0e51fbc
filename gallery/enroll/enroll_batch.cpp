#include "enroll/enroll_batch.hpp"

#include <omp.h>

#include <chrono>
#include <optional>

#include "bake/template.hpp"
#include "mpuface/error.hpp"
#include "mpuface/scan_io.hpp"

namespace mpuface {

namespace {

struct Outcome {
  std::optional<EnrollResult> result;
  std::string error;
};

Outcome build_one(const EnrollJob& job, const EnrollSettings& settings,
                  const ScanReadOptions& read) {
  Outcome out;
  try {
    const std::string bytes = read_file_bytes(job.path);
    const Scan scan = parse_scan(bytes, detect_format(job.path, bytes), job.path.string(), read);
    out.result = build_template(scan, job.path.filename().string(), fnv1a64(bytes), settings);
  } catch (const Error& e) {
    out.error = e.what();
  }
  return out;
}

}  // namespace

std::vector<EnrollJob> manifest_jobs(const std::filesystem::path& manifest_path,
                                     const std::string& role) {
  const Manifest manifest = read_manifest(manifest_path);
  std::vector<EnrollJob> jobs;
  for (const ManifestEntry& e : manifest.entries) {
    if (role.empty() || e.role == role) {
      jobs.push_back({e.subject, manifest_path.parent_path() / e.path});
    }
  }
  if (jobs.empty()) {
    throw Error(ErrorKind::kUsage,
                manifest_path.string() + " has no rows with role '" + role + "'");
  }
  return jobs;
}

EnrollBatchReport enroll_batch(GalleryStore& store, const std::vector<EnrollJob>& jobs,
                               const EnrollSettings& settings,
                               const std::function<void(std::size_t)>& progress,
                               const ScanReadOptions& read) {
  EnrollBatchReport report;
  const auto t0 = std::chrono::steady_clock::now();
  std::size_t done = 0;
  const std::size_t chunk = static_cast<std::size_t>(omp_get_max_threads()) * 2;
  for (std::size_t begin = 0; begin < jobs.size(); begin += chunk) {
    const std::size_t end = std::min(jobs.size(), begin + chunk);
    std::vector<Outcome> outcomes(end - begin);
#pragma omp parallel for schedule(dynamic, 1)
    for (std::size_t i = begin; i < end; ++i)
      outcomes[i - begin] = build_one(jobs[i], settings, read);
    for (std::size_t i = begin; i < end; ++i) {
      Outcome& out = outcomes[i - begin];
      if (!out.result) {
        report.rejected.emplace_back(jobs[i], out.error);
      } else {
        const EnrollResult& r = *out.result;
        EnrolledTemplate t;
        t.id = store.enroll(jobs[i].subject, r.tmpl, r.registered, r.quality);
        t.job = jobs[i];
        t.bytes = r.tmpl.grid.payload_bytes();
        t.bricks = r.tmpl.grid.brick_count();
        t.timings = r.timings;
        t.quality = r.quality;
        report.total.preprocess_ms += r.timings.preprocess_ms;
        report.total.fit_ms += r.timings.fit_ms;
        report.total.bake_ms += r.timings.bake_ms;
        report.enrolled.push_back(std::move(t));
      }
      if (progress) progress(++done);
    }
  }
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return report;
}

}  // namespace mpuface
