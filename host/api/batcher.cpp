#include "api/batcher.hpp"

#include <algorithm>

#include "mpuface/error.hpp"

namespace mpuface::api {

IdentifyBatcher::IdentifyBatcher(std::size_t max_batch, double window_ms, RunFn run)
    : max_batch_(std::max<std::size_t>(1, max_batch)),
      window_(std::max(0.0, window_ms)),
      run_(std::move(run)),
      thread_([this] { loop(); }) {}

IdentifyBatcher::~IdentifyBatcher() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  thread_.join();
}

BatchOutcome IdentifyBatcher::submit(ProbeFrames probe) {
  std::future<BatchOutcome> result;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (stopping_) throw Error(ErrorKind::kInternal, "identify: the engine is closing");
    Pending p;
    p.probe = std::move(probe);
    p.queued = Clock::now();
    result = p.done.get_future();
    queue_.push_back(std::move(p));
  }
  wake_.notify_all();
  return result.get();
}

std::uint64_t IdentifyBatcher::batches() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return batches_;
}

std::uint64_t IdentifyBatcher::probes() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return probes_;
}

std::size_t IdentifyBatcher::queued() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return queue_.size();
}

void IdentifyBatcher::hold_next_batch_until(std::size_t probes) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    hold_until_ = probes;
  }
  wake_.notify_all();
}

void IdentifyBatcher::loop() {
  for (;;) {
    std::vector<Pending> batch;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock,
                 [&] { return stopping_ || (!queue_.empty() && queue_.size() >= hold_until_); });
      if (queue_.empty()) return;  // stopping, nothing left
      hold_until_ = 0;
      if (window_.count() > 0 && !stopping_) {
        const Clock::time_point until =
            queue_.front().queued + std::chrono::duration_cast<Clock::duration>(window_);
        wake_.wait_until(lock, until, [&] { return stopping_ || queue_.size() >= max_batch_; });
      }
      const std::size_t n = std::min(max_batch_, queue_.size());
      for (std::size_t i = 0; i < n; ++i) {
        batch.push_back(std::move(queue_.front()));
        queue_.pop_front();
      }
      ++batches_;
      probes_ += n;
    }
    run_batch(batch);
  }
}

void IdentifyBatcher::run_batch(std::vector<Pending>& batch) {
  const Clock::time_point start = Clock::now();
  std::vector<ProbeFrames> probes;
  for (const Pending& p : batch) probes.push_back(p.probe);
  try {
    BatchRun run = run_(probes);
    if (run.candidates.size() != batch.size()) {
      throw Error(ErrorKind::kInternal, "identify: a batch of " + std::to_string(batch.size()) +
                                            " probes returned " +
                                            std::to_string(run.candidates.size()) + " results");
    }
    const double match_ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
    for (std::size_t i = 0; i < batch.size(); ++i) {
      BatchOutcome o;
      o.candidates = std::move(run.candidates[i]);
      o.templates = run.templates;
      o.batch_probes = batch.size();
      o.queue_ms = std::chrono::duration<double, std::milli>(start - batch[i].queued).count();
      o.match_ms = match_ms;
      batch[i].done.set_value(std::move(o));
    }
  } catch (...) {
    for (Pending& p : batch) {
      try {
        p.done.set_exception(std::current_exception());
      } catch (const std::future_error&) {  // this probe's result was already set
      }
    }
  }
}

}  // namespace mpuface::api
