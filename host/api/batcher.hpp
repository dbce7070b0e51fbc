// Batching of concurrent identifications: probes that are ready while a batch runs wait
// and go together into the next one, so that N clients cost one matching launch (one OpenCL
// launch for "adaptive") instead of N. This is group commit: an idle batcher starts a batch at
// once, so a lone probe waits for nothing; under load the batch grows to what arrived meanwhile.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <exception>
#include <functional>
#include <future>
#include <mutex>
#include <thread>
#include <vector>

#include "identify/identify.hpp"
#include "mpuface/scan.hpp"

namespace mpuface::api {

struct BatchOutcome {
  std::vector<Candidate> candidates;  // every subject, ranked (the caller keeps its k)
  std::size_t templates = 0;          // the gallery the batch was matched against
  std::size_t batch_probes = 0;
  double queue_ms = 0, match_ms = 0;
};

class IdentifyBatcher {
 public:
  struct BatchRun {
    std::vector<std::vector<Candidate>> candidates;  // one list per probe, in order
    std::size_t templates = 0;
  };
  // Matches probes[i] against the current gallery; may throw (every probe of the batch then
  // gets the exception).
  using RunFn = std::function<BatchRun(const std::vector<ProbeFrames>& probes)>;

  // max_batch >= 1 probes a batch; window_ms > 0: a batch waits that long after its first probe
  // for more (up to max_batch).
  IdentifyBatcher(std::size_t max_batch, double window_ms, RunFn run);
  ~IdentifyBatcher();  // finishes the queued probes, then stops the thread
  IdentifyBatcher(const IdentifyBatcher&) = delete;
  IdentifyBatcher& operator=(const IdentifyBatcher&) = delete;

  // Blocks until the probe's batch has run; rethrows the batch's exception. The frames must
  // outlive the call.
  BatchOutcome submit(const Scan& probe) { return submit(ProbeFrames{&probe}); }
  BatchOutcome submit(ProbeFrames probe);

  std::uint64_t batches() const;
  std::uint64_t probes() const;
  std::size_t queued() const;  // probes waiting for a batch now

  // For tests: the next batch starts only once at least `probes` probes are queued (or the
  // batcher stops), so that a test can force the overlap it is about instead of depending on
  // the scheduler. 0 releases a hold.
  void hold_next_batch_until(std::size_t probes);

 private:
  using Clock = std::chrono::steady_clock;
  struct Pending {
    ProbeFrames probe;
    Clock::time_point queued;
    std::promise<BatchOutcome> done;
  };
  void loop();
  void run_batch(std::vector<Pending>& batch);

  const std::size_t max_batch_;
  const std::chrono::duration<double, std::milli> window_;
  RunFn run_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<Pending> queue_;
  bool stopping_ = false;
  std::size_t hold_until_ = 0;  // hold_next_batch_until
  std::uint64_t batches_ = 0, probes_ = 0;
  std::thread thread_;  // last: started once the members above exist
};

}  // namespace mpuface::api
