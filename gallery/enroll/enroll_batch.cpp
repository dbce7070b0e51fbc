#include "enroll/enroll_batch.hpp"

#include <omp.h>

#include <chrono>
#include <condition_variable>
#include <exception>
#include <mutex>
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
  } catch (const std::exception& e) {  // e.g. out of memory: this scan's failure, not the batch's
    out.error = job.path.string() + ": " + e.what();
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
    // The files are read and hashed in parallel; what is skipped is decided in the jobs' order.
    std::vector<std::optional<std::uint64_t>> hashes(jobs.size());
#pragma omp parallel for schedule(dynamic, 1)
    for (std::size_t i = 0; i < jobs.size(); ++i) {
      try {
        hashes[i] = fnv1a64(read_file_bytes(jobs[i].path));
      } catch (const std::exception&) {
        // left to build_one, which reports it (nothing may leave an OpenMP loop)
      }
    }
    std::set<std::pair<std::string, std::uint64_t>> seen;
    for (std::size_t i = 0; i < jobs.size(); ++i) {
      if (!hashes[i]) continue;
      const std::uint64_t hash = *hashes[i];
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
  // Job i's outcome into the store and the report, in the jobs' order (ids as one thread gives).
  const auto write = [&](std::size_t i, Outcome& out) {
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
  };
  // Every thread builds one job after another, taken in order. A finished build waits (at most
  // `window` jobs ahead of the writing) until the jobs before it are written; whichever thread
  // finds the next job in order ready writes it, while the others go on building. So no thread
  // waits for a chunk's slowest build or for the store.
  const std::size_t n = jobs.size();
  const std::size_t window = 2 * static_cast<std::size_t>(omp_get_max_threads());
  std::vector<std::optional<Outcome>> ready(n);
  std::mutex mutex;
  std::condition_variable progressed;
  std::size_t next_job = 0, next_write = 0;
  bool writing = false;
  std::exception_ptr failure;
#pragma omp parallel
  {
    for (;;) {
      std::size_t i = 0;
      {
        std::unique_lock<std::mutex> lock(mutex);
        progressed.wait(lock,
                        [&] { return failure || next_job >= n || next_job < next_write + window; });
        if (failure || next_job >= n) break;
        i = next_job++;
      }
      Outcome built = skip[i] ? Outcome{} : build_one(jobs[i], settings, read);
      std::unique_lock<std::mutex> lock(mutex);
      ready[i] = std::move(built);
      // Write what is next in order, one writer at a time; a writer looks again after each
      // write, so an outcome that arrived meanwhile is never left behind.
      while (!writing && !failure && next_write < n && ready[next_write]) {
        writing = true;
        Outcome out = std::move(*ready[next_write]);
        ready[next_write].reset();
        const std::size_t k = next_write;
        lock.unlock();
        try {
          write(k, out);
        } catch (...) {
          lock.lock();
          failure = std::current_exception();
          writing = false;
          break;
        }
        lock.lock();
        ++next_write;
        writing = false;
        progressed.notify_all();
      }
      progressed.notify_all();
    }
  }
  if (failure) std::rethrow_exception(failure);
  if (next_write != n) throw Error(ErrorKind::kInternal, "enroll_batch: a job was never written");
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return report;
}

}  // namespace mpuface
