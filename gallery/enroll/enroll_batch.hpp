// Enrolling many scans: templates built in parallel (OpenMP, one scan a thread), written in
// input order, one transaction each, so an interrupted run keeps every template it reported.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "enroll/enroll.hpp"
#include "mpuface/manifest.hpp"
#include "mpuface/scan_options.hpp"
#include "store/gallery_store.hpp"

namespace mpuface {

struct EnrollJob {
  std::string subject;
  std::filesystem::path path;
};

struct EnrolledTemplate {
  std::int64_t id = 0;
  EnrollJob job;
  std::size_t bytes = 0, bricks = 0;  // bytes: the template as stored (serialize_template)
  EnrollTimings timings;
  AcquisitionQuality quality;  // of the scan, as stored with the template
};

// A job skipped because its scan is already enrolled for its subject.
struct SkippedJob {
  EnrollJob job;
  std::int64_t template_id = 0;  // the template enrolled from the same bytes
};

struct EnrollBatchOptions {
  // A scan whose bytes are already enrolled for its subject (GalleryStore::find_source), or
  // that appears twice in the jobs, is skipped: running the same jobs again, or after an
  // interruption, enrolls only what is missing.
  bool skip_enrolled = false;
  // Each subject's existing templates are replaced by the ones this batch enrolls (deleted in
  // the transaction of the subject's first new template; a subject none of whose scans enroll
  // keeps its templates).
  bool replace = false;
};

struct EnrollBatchReport {
  std::vector<EnrolledTemplate> enrolled;
  std::vector<SkippedJob> skipped;
  std::vector<std::pair<EnrollJob, std::string>> rejected;  // with the reason
  EnrollTimings total;
  double seconds = 0;  // wall clock
};

// Rows of `manifest_path` with `role` (empty = every row); paths relative to its folder.
std::vector<EnrollJob> manifest_jobs(const std::filesystem::path& manifest_path,
                                     const std::string& role);

// Every scan is read with `read` (units, up axis, the camera of depth images).
EnrollBatchReport enroll_batch(GalleryStore& store, const std::vector<EnrollJob>& jobs,
                               const EnrollSettings& settings,
                               const std::function<void(std::size_t done)>& progress = {},
                               const ScanReadOptions& read = {},
                               const EnrollBatchOptions& options = {});

}  // namespace mpuface
