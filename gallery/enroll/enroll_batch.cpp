#include "enroll/enroll_batch.hpp"

#include <omp.h>

#include <chrono>
#include <optional>
#include <set>
#include <utility>

#include "bake/template.hpp"
#include "enroll/cohort.hpp"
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
                               const ScanReadOptions& read, const EnrollBatchOptions& options) {
  EnrollBatchReport report;
  const auto t0 = std::chrono::steady_clock::now();
  std::size_t done = 0;
  // What is already there (skip_enrolled) is decided before anything is built, from the files'
  // bytes; a file that cannot be read is left to build_one, which reports it.
  std::vector<char> skip(jobs.size(), 0);
  if (options.skip_enrolled && !options.replace) {
    std::set<std::pair<std::string, std::uint64_t>> seen;
    for (std::size_t i = 0; i < jobs.size(); ++i) {
      std::uint64_t hash = 0;
      try {
        hash = fnv1a64(read_file_bytes(jobs[i].path));
      } catch (const Error&) {
        continue;
      }
      if (!seen.insert({jobs[i].subject, hash}).second) {
        skip[i] = 1;
        report.skipped.push_back({jobs[i], 0});  // twice in this batch
      } else if (const auto id = store.find_source(jobs[i].subject, hash)) {
        skip[i] = 1;
        report.skipped.push_back({jobs[i], *id});
      }
    }
  }
  std::set<std::string> replaced;  // subjects whose old templates are gone
  // With a cohort in the store, each new template's statistics against it (cohort.hpp).
  const CohortScorer cohort(store, {}, IcpSettings{});
  const std::size_t chunk = static_cast<std::size_t>(omp_get_max_threads()) * 2;
  for (std::size_t begin = 0; begin < jobs.size(); begin += chunk) {
    const std::size_t end = std::min(jobs.size(), begin + chunk);
    std::vector<Outcome> outcomes(end - begin);
#pragma omp parallel for schedule(dynamic, 1)
    for (std::size_t i = begin; i < end; ++i) {
      if (!skip[i]) outcomes[i - begin] = build_one(jobs[i], settings, read);
    }
    for (std::size_t i = begin; i < end; ++i) {
      Outcome& out = outcomes[i - begin];
      if (skip[i]) {
        // reported above
      } else if (!out.result) {
        report.rejected.emplace_back(jobs[i], out.error);
      } else {
        const EnrollResult& r = *out.result;
        EnrolledTemplate t;
        const bool first = options.replace && replaced.insert(jobs[i].subject).second;
        t.id = store.enroll(jobs[i].subject, r.tmpl, r.registered, r.quality, first,
                            cohort.stats(r.tmpl, jobs[i].subject));
        t.job = jobs[i];
        t.bytes = serialize_template(r.tmpl).size();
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
