#include "cli/sharded_backend.hpp"

#include <algorithm>
#include <chrono>

#include "api/engine_shard.hpp"
#include "api/status.hpp"
#include "core/clock.hpp"
#include "mpuface/error.hpp"
#include "store/gallery_shard.hpp"

namespace mpuface::cli {

namespace {

using Clock = std::chrono::steady_clock;

// The first reply (in rank order) that failed, as an error.
void throw_failed(const std::vector<ShardReply>& replies, StatusCode ignored = StatusCode::kOk) {
  for (const ShardReply& r : replies) {
    if (r.code != StatusCode::kOk && r.code != ignored) throw api::StatusError(r.code, r.message);
  }
}

// The frames matching tries (PreparedProbe::frames), as copies that travel in a command.
std::vector<Scan> frames_of(const PreparedProbe& p) {
  std::vector<Scan> out;
  for (const Scan* f : p.frames()) out.push_back(*f);
  return out;
}

}  // namespace

ShardedBackend::ShardedBackend(Engine& local, ShardExchange& exchange, std::string name,
                               std::size_t max_batch, const std::vector<ShardReply>& started)
    : local_(local), exchange_(exchange), name_(std::move(name)), max_batch_(max_batch) {
  count(started);
}

void ShardedBackend::count(const std::vector<ShardReply>& replies) {
  std::uint64_t subjects = 0, templates = 0;
  for (const ShardReply& r : replies) {
    subjects += r.subjects;
    templates += r.templates;
  }
  std::lock_guard<std::mutex> lock(mutex_);
  subjects_ = subjects;
  templates_ = templates;
}

CommandOutcome ShardedBackend::submit(Job& job) {
  job.queued = Clock::now();
  std::future<CommandOutcome> done = job.done.get_future();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (stopping_) {
      throw api::StatusError(StatusCode::kInternal, "the sharded service is stopping");
    }
    queue_.push_back(&job);
  }
  queued_.notify_one();
  return done.get();
}

void ShardedBackend::stop() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  queued_.notify_one();
}

void ShardedBackend::run() {
  for (;;) {
    std::vector<Job*> jobs;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      queued_.wait(lock, [&] { return stopping_ || !queue_.empty(); });
      if (queue_.empty()) break;  // stopping, and nothing is left to do
      // The identifies at the front go together (at most max_batch); anything else alone.
      jobs.push_back(queue_.front());
      queue_.pop_front();
      while (jobs.front()->identify && !queue_.empty() && queue_.front()->identify &&
             jobs.size() < max_batch_) {
        jobs.push_back(queue_.front());
        queue_.pop_front();
      }
    }
    if (jobs.front()->identify) {
      run_batch(jobs);
      continue;
    }
    exchange_.broadcast(jobs.front()->command);
    CommandOutcome out = run_command(local_, jobs.front()->command, exchange_);
    count(out.replies);
    jobs.front()->done.set_value(std::move(out));
  }
  const std::string stop = stop_command();
  exchange_.broadcast(stop);
  run_command(local_, stop, exchange_);
}

void ShardedBackend::run_batch(std::vector<Job*>& jobs) {
  const Clock::time_point start = Clock::now();
  std::vector<std::vector<Scan>> probes;
  // One top_k for the batch: the largest any caller needs (0, every subject, if any needs all).
  std::size_t top_k = 1;
  for (Job* j : jobs) {
    probes.push_back(std::move(j->frames));
    const std::size_t need = EngineShard::top_k_for(local_, j->k);
    top_k = (top_k == 0 || need == 0) ? 0 : std::max(top_k, need);
  }
  const std::string command = identify_command(probes, top_k);
  exchange_.broadcast(command);
  CommandOutcome out = run_command(local_, command, exchange_);
  count(out.replies);
  const double match_ms = ms_since(start);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ++batches_;
    batched_probes_ += jobs.size();
  }
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    CommandOutcome one;
    one.command = out.command;
    one.replies = out.replies;
    if (i < out.rankings.size()) one.rankings.push_back(std::move(out.rankings[i]));
    jobs[i]->queue_ms = std::chrono::duration<double, std::milli>(start - jobs[i]->queued).count();
    jobs[i]->match_ms = match_ms;
    jobs[i]->batch = jobs.size();
    jobs[i]->done.set_value(std::move(one));
  }
}

Status ShardedBackend::enroll(const Scan& scan, const std::string& subject, Enrollment& out,
                              const std::string& source_name) {
  const Clock::time_point t0 = Clock::now();
  const Status s = api::guarded([&] {
    const EnrollResult built = EngineShard::build(local_, scan, subject, source_name);
    const std::size_t owner = shard_of(subject, static_cast<std::size_t>(exchange_.size()));
    Job job;
    job.command = enroll_command(owner, built, subject, source_name);
    const CommandOutcome o = submit(job);
    throw_failed(o.replies);
    out = o.replies.at(owner).enrollment;
    out.landmarks = landmark_method_name(built.landmarks);
    out.quality = built.quality;
    out.ms = ms_since(t0);
  });
  std::lock_guard<std::mutex> lock(mutex_);
  ++(s.ok() ? enrolls_ : failures_);
  return s;
}

Status ShardedBackend::remove(const std::string& subject, std::size_t* templates_removed) {
  const Status s = api::guarded([&] {
    if (subject.empty()) throw Error(ErrorKind::kUsage, "the subject id is empty");
    Job job;
    job.command = remove_command(subject);
    const CommandOutcome o = submit(job);
    throw_failed(o.replies, StatusCode::kNotFound);
    std::size_t removed = 0;
    for (const ShardReply& r : o.replies) removed += r.removed;
    if (templates_removed) *templates_removed = removed;
    if (removed == 0) {
      throw api::StatusError(StatusCode::kNotFound,
                             "subject '" + subject + "' is not in the gallery '" + name_ + "'");
    }
  });
  std::lock_guard<std::mutex> lock(mutex_);
  ++(s.ok() ? removes_ : failures_);
  return s;
}

Status ShardedBackend::identify(const Scan& probe, std::size_t k, IdentifyResult& out,
                                const std::string& source_name) {
  const Clock::time_point t0 = Clock::now();
  const Status s = api::guarded([&] {
    out = {};
    const PreparedProbe p = EngineShard::prepare(local_, probe, source_name);
    out.prepare_ms = p.ms;
    out.quality = acquisition_quality(p);
    Job job;
    job.identify = true;
    job.k = k;
    job.frames = frames_of(p);
    out.frames = job.frames.size();
    const CommandOutcome o = submit(job);
    throw_failed(o.replies);
    if (o.rankings.size() != 1) throw Error(ErrorKind::kInternal, "a probe without its ranking");
    EngineShard::decide(local_, o.rankings.front(), k, out);
    for (const ShardReply& r : o.replies) out.templates += r.templates;
    out.batch_probes = job.batch;
    out.queue_ms = job.queue_ms;
    out.match_ms = job.match_ms;
    out.total_ms = ms_since(t0);
  });
  std::lock_guard<std::mutex> lock(mutex_);
  ++(s.ok() ? identifies_ : failures_);
  return s;
}

Status ShardedBackend::verify(const Scan& probe, const std::string& subject, VerifyResult& out,
                              const std::string& source_name) {
  const Clock::time_point t0 = Clock::now();
  const Status s = api::guarded([&] {
    out = {};
    const PreparedProbe p = EngineShard::prepare(local_, probe, source_name);
    const std::vector<Scan> frames = frames_of(p);
    Job job;
    job.command = verify_command(frames, subject);
    const CommandOutcome o = submit(job);
    throw_failed(o.replies);
    // The subject's best template over the ranks that hold it (one, for shards split by subject).
    const ShardReply* best = nullptr;
    for (const ShardReply& r : o.replies) {
      if (r.found && (!best || r.verification.score > best->verification.score)) best = &r;
    }
    if (!best) {
      throw api::StatusError(StatusCode::kNotFound,
                             "subject '" + subject + "' is not in the gallery '" + name_ + "'");
    }
    out = best->verification;
    out.frames = frames.size();
    out.quality = acquisition_quality(p);
    out.total_ms = ms_since(t0);
  });
  std::lock_guard<std::mutex> lock(mutex_);
  ++(s.ok() ? verifies_ : failures_);
  return s;
}

EngineStats ShardedBackend::stats() const {
  const EngineStats local = local_.stats();
  EngineStats s;
  s.gallery = name_;
  s.matcher = local.matcher;
  s.device = local.device;
  std::lock_guard<std::mutex> lock(mutex_);
  s.subjects = subjects_;
  s.templates = templates_;
  s.enrolls = enrolls_;
  s.removes = removes_;
  s.identifies = identifies_;
  s.verifies = verifies_;
  s.batches = batches_;
  s.batched_probes = batched_probes_;
  s.failures = failures_;
  return s;
}

}  // namespace mpuface::cli
