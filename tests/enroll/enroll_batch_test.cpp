// Batch enrollment (gallery/enroll/enroll_batch.hpp) on 2 threads against 1: builds finish in
// any order, yet the store's ids, the report's order, the rejections and the skips are those of
// the jobs' order, so the two galleries hold the same templates under the same ids. A write that
// fails (here an empty subject label) leaves the batch as an Error, never a crash, with the jobs
// before it stored.
#include <omp.h>

#include <fstream>

#include <gtest/gtest.h>

#include "bake/template.hpp"
#include "enroll/enroll_batch.hpp"
#include "mpuface/scan_io.hpp"
#include "synth/capture.hpp"
#include "synth/face_model.hpp"
#include "test_util.hpp"

namespace mpuface {
namespace {

using testing::temp_dir;

// Six built-in subjects' frontal1 scans (seed 11), a file that is not a scan, and the first
// scan again under its own subject (skipped: already in this batch).
std::vector<EnrollJob> jobs_in(const std::filesystem::path& dir) {
  static const std::vector<Scan> scans = [] {
    const synth::FaceModel model = synth::subdivide(synth::builtin_face_model());
    std::vector<Scan> out;
    for (int s = 1; s <= 6; ++s) {
      out.push_back(
          synth::capture_scan(model, synth::make_preset("gavabdb"), 11, s, "frontal1").scan);
    }
    return out;
  }();
  std::vector<EnrollJob> jobs;
  for (std::size_t s = 0; s < scans.size(); ++s) {
    const std::filesystem::path f = dir / ("cara" + std::to_string(s + 1) + "_frontal1.ply");
    write_scan(scans[s], f);
    jobs.push_back({"cara" + std::to_string(s + 1), f});
    if (s == 2) {
      const std::filesystem::path bad = dir / "broken.ply";
      std::ofstream(bad) << "ply\nformat ascii 1.0\nelement vertex 3\nend_header\n1 2\n";
      jobs.push_back({"broken", bad});
    }
  }
  jobs.push_back(jobs.front());
  return jobs;
}

struct Stored {
  std::int64_t id;
  std::string subject;
  std::uint32_t checksum;
  bool operator==(const Stored& o) const {
    return id == o.id && subject == o.subject && checksum == o.checksum;
  }
};

std::vector<Stored> contents(const GalleryStore& store) {
  std::vector<Stored> out;
  for (const GalleryStore::Loaded& l : store.load_templates()) {
    out.push_back({l.row.id, l.row.subject, crc32(serialize_template(l.tmpl))});
  }
  return out;
}

EnrollBatchReport enroll_with(int threads, const std::filesystem::path& dir, GalleryStore& store) {
  const int before = omp_get_max_threads();
  omp_set_num_threads(threads);
  EnrollBatchOptions options;
  options.skip_enrolled = true;
  const EnrollBatchReport r = enroll_batch(store, jobs_in(dir), EnrollSettings{}, {}, {}, options);
  omp_set_num_threads(before);
  return r;
}

TEST(EnrollBatch, TwoThreadsStoreWhatOneThreadStoresInTheJobsOrder) {
  const auto one_dir = temp_dir("enroll_batch_one"), two_dir = temp_dir("enroll_batch_two");
  GalleryStore one = GalleryStore::open(one_dir / "g.db", true);
  GalleryStore two = GalleryStore::open(two_dir / "g.db", true);
  const EnrollBatchReport r1 = enroll_with(1, one_dir, one);
  std::vector<std::size_t> progress;
  omp_set_num_threads(2);
  EnrollBatchOptions options;
  options.skip_enrolled = true;
  const EnrollBatchReport r2 = enroll_batch(
      two, jobs_in(two_dir), EnrollSettings{}, [&](std::size_t done) { progress.push_back(done); },
      {}, options);
  ASSERT_EQ(r2.enrolled.size(), 6u);
  ASSERT_EQ(r2.rejected.size(), 1u);
  EXPECT_EQ(r2.rejected.front().first.subject, "broken");
  ASSERT_EQ(r2.skipped.size(), 1u);
  for (std::size_t i = 0; i < r2.enrolled.size(); ++i) {
    EXPECT_EQ(r2.enrolled[i].job.subject, "cara" + std::to_string(i + 1));
    EXPECT_EQ(r2.enrolled[i].id, r1.enrolled[i].id);
    if (i > 0) {
      EXPECT_GT(r2.enrolled[i].id, r2.enrolled[i - 1].id);
    }
  }
  // One call a job, in order, whichever thread wrote it.
  ASSERT_EQ(progress.size(), 8u);
  for (std::size_t i = 0; i < progress.size(); ++i) EXPECT_EQ(progress[i], i + 1);
  EXPECT_EQ(contents(two), contents(one));
}

TEST(EnrollBatch, AFailingWriteEndsTheBatchWithItsErrorAfterTheJobsBeforeIt) {
  const auto dir = temp_dir("enroll_batch_fail");
  GalleryStore store = GalleryStore::open(dir / "g.db", true);
  std::vector<EnrollJob> jobs = jobs_in(dir);
  jobs.resize(3);
  jobs[1].subject.clear();  // the store refuses an empty label
  omp_set_num_threads(2);
  testing::expect_error([&] { enroll_batch(store, jobs, EnrollSettings{}); }, ErrorKind::kUsage,
                        "the subject label is empty");
  const std::vector<Stored> stored = contents(store);
  ASSERT_GE(stored.size(), 1u);
  EXPECT_EQ(stored.front().subject, "cara1");
  for (const Stored& s : stored) EXPECT_NE(s.subject, "cara3");  // never written after it
}

}  // namespace
}  // namespace mpuface
