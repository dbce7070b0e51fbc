// Inside the Engine (engine.hpp): the gallery as immutable versions. Every identify or verify
// works on the version that was current when its matching began; enroll and remove build the
// next version (sharing the unchanged templates), prepare the matcher on it and switch, all under
// one writer lock. The matcher is re-prepared on every change (an O(gallery) device upload for
// "adaptive", kd-trees / BVHs for the baselines): docs/benchmarks.md measures what that costs.
#pragma once

#include <atomic>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <optional>
#include <shared_mutex>  // std::shared_lock
#include <string>
#include <vector>

#include "api/batcher.hpp"
#include "api/writer_first_mutex.hpp"
#include "enroll/enroll.hpp"
#include "face/probe.hpp"
#include "identify/identify.hpp"
#include "match/matcher.hpp"
#include "mpuface/engine.hpp"
#include "store/gallery_store.hpp"

namespace mpuface {

struct GalleryVersion {
  LoadedGallery index;  // subjects, template ids, sources (its `templates` stay empty)
  std::vector<std::shared_ptr<const Template>> templates;
  std::vector<std::shared_ptr<const Scan>> scans;  // the baselines' registered scans, else empty
  std::optional<GalleryCalibration> calibration;   // the store's (`mpuface calibrate`), if any
  std::vector<GalleryItem> items() const;
};

// At most `limit` holders at once (a counting semaphore with a run-time limit).
class Slots {
 public:
  explicit Slots(std::size_t limit) : free_(limit) {}
  void acquire() {
    std::unique_lock<std::mutex> lock(mutex_);
    freed_.wait(lock, [&] { return free_ > 0; });
    --free_;
  }
  void release() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      ++free_;
    }
    freed_.notify_one();
  }

 private:
  std::mutex mutex_;
  std::condition_variable freed_;
  std::size_t free_;
};

struct Engine::Impl {
  EngineSettings settings;
  ProbeSettings probe;
  EnrollSettings enroll;
  IdentifySettings identify;
  bool needs_scans = false;

  GalleryStore store;      // used under write_mutex only
  std::mutex write_mutex;  // serialises enroll, remove and check
  // The store's data_version (GalleryStore) when `current` was loaded or last checked, under
  // write_mutex: another value means another connection (the CLI, a second server) committed.
  std::int64_t seen_version = 0;
  // Shared: a matching runs; unique: the version switches. A waiting switch goes before new
  // matchings (WriterFirstMutex), so enrolls and removes finish under load.
  api::WriterFirstMutex match_mutex;
  std::shared_ptr<const GalleryVersion> current;  // read and written under match_mutex
  std::unique_ptr<Matcher> matcher;               // prepared on `current`
  std::unique_ptr<api::IdentifyBatcher> batcher;
  std::unique_ptr<Slots> preparations;  // EngineSettings::max_preparations

  std::atomic<std::uint64_t> enrolls{0}, removes{0}, identifies{0}, verifies{0}, failures{0};

  Impl(GalleryStore s, const EngineSettings& es);

  // Prepares the matcher on `next` and makes it current (unique lock on match_mutex).
  void publish(std::shared_ptr<const GalleryVersion> next);
  // The gallery is the truth: where another connection committed since the last look, the whole
  // gallery is loaded again and published before the caller matches (identify, verify).
  void refresh_if_changed();
  // ... with a file that is not a (sound) gallery as api::StatusError(kCorruptGallery).
  void refresh_checked();
  std::shared_ptr<const GalleryVersion> snapshot();
  // The distinct subjects of `v`, counted once a version (stats() runs on every health request,
  // and on every command of a sharded service).
  std::size_t subject_count(const std::shared_ptr<const GalleryVersion>& v);
  std::mutex count_mutex;
  // The version counted_subjects is of (weak: it keeps no templates alive; compared by owner).
  std::weak_ptr<const GalleryVersion> counted;
  std::size_t counted_subjects = 0;
  // The batcher's work: probes against the current version, one match_batch.
  api::IdentifyBatcher::BatchRun match_probes(const std::vector<ProbeFrames>& probes);
  Status count(Status s);  // counts a failure, returns s

  // What enroll, identify and verify are made of, also run apart by a sharded service
  // (engine_shard.hpp). Each throws Error / api::StatusError.
  // The probe checked (check_scan) and prepared in a preparation slot.
  PreparedProbe prepare(const Scan& probe, const std::string& name);
  // enroll's two halves: the template built in the calling thread (the subject and the scan
  // checked first), then its cohort statistics, the store write and the switch (write_mutex).
  EnrollResult build_enrollment(const Scan& scan, const std::string& subject,
                                const std::string& name);
  Enrollment commit_enrollment(EnrollResult r, const std::string& subject, const std::string& name);
  // The first k (0 = all) of the ranked candidates as out.candidates, and the open-set decision.
  void decide(const std::vector<Candidate>& ranked, std::size_t k, IdentifyResult& out);
  // The matching of verify() on `current`: the subject's templates against the probe's frames;
  // nullopt when the subject is not in the gallery. `calibrated`: the threshold was the
  // gallery's calibrated one.
  std::optional<Verification> verify_prepared(const ProbeFrames& frames, const std::string& subject,
                                              bool& calibrated);
  // f() while holding a preparation slot.
  template <class F>
  auto prepared(F&& f) {
    preparations->acquire();
    struct Release {
      Slots& s;
      ~Release() { s.release(); }
    } release{*preparations};
    return f();
  }
};

// Error(kParse) naming `name` for a scan over `max_points` points or with inconsistent arrays
// (validate_scan): what enroll, identify and verify check before any work.
void check_scan(const Scan& scan, const std::string& name, std::size_t max_points);

// The whole store loaded as a version (with the registered scans when `with_scans`).
std::shared_ptr<const GalleryVersion> load_version(const GalleryStore& store, bool with_scans);

}  // namespace mpuface
