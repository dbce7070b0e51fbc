// The Engine (mpuface/engine.hpp): opening, identification, verification and statistics. The
// gallery versions, enroll and remove are in engine_gallery.cpp; the batching in batcher.cpp.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <set>
#include <thread>

#include "api/engine_impl.hpp"
#include "api/status.hpp"
#include "core/clock.hpp"
#include "enroll/calibrate.hpp"
#include "mpuface/error.hpp"

namespace mpuface {

namespace {

using Clock = std::chrono::steady_clock;

// Errors of opening or loading the file that mean "not a (sound) gallery" become kCorruptGallery.
template <class F>
auto as_corrupt_gallery(F&& f) {
  try {
    return f();
  } catch (const Error& e) {
    if (e.kind() == ErrorKind::kUsage || e.kind() == ErrorKind::kParse) {
      throw api::StatusError(StatusCode::kCorruptGallery, e.what());
    }
    throw;
  }
}

RankedCandidate ranked(const Candidate& c) {
  RankedCandidate r;
  r.rank = c.rank;
  r.subject = c.subject;
  r.template_id = c.template_id;
  r.score = c.result.score;
  r.normalised_score = c.normalised_score;
  r.mse_mm2 = c.result.mse_mm2;
  r.inlier_fraction = c.result.inlier_fraction;
  return r;
}

}  // namespace

void check_scan(const Scan& scan, const std::string& name, std::size_t max_points) {
  if (scan.points.size() > max_points) {
    throw_parse(name, std::to_string(scan.points.size()) + " points, more than the " +
                          std::to_string(max_points) + " allowed");
  }
  validate_scan(scan, name);
}

Engine::Impl::Impl(GalleryStore s, const EngineSettings& es) : settings(es), store(std::move(s)) {
  const std::vector<std::string> offered = matcher_names(true);
  if (std::find(offered.begin(), offered.end(), es.matcher) == offered.end()) {
    std::string known;
    for (const std::string& n : offered) known += (known.empty() ? "" : ", ") + n;
    throw Error(ErrorKind::kUsage, "unknown matcher '" + es.matcher + "' (" + known + ")");
  }
  if (!(es.verify_threshold >= 0 && es.verify_threshold <= 1)) {
    throw Error(ErrorKind::kUsage, "verify_threshold must lie in [0, 1]");
  }
  if (!(es.batch_window_ms >= 0 && es.batch_window_ms <= 10000)) {
    throw Error(ErrorKind::kUsage, "batch_window_ms must lie in [0, 10000]");
  }
  probe.face = enroll;  // the probes are prepared like the gallery scans
  identify.top_k = 0;   // every subject: each caller keeps its own k
  identify.rerank = es.rerank;
  needs_scans = matcher_needs_scans(es.matcher);
  const std::size_t cores = std::max(1u, std::thread::hardware_concurrency());
  preparations = std::make_unique<Slots>(es.max_preparations ? es.max_preparations : cores);
  matcher = make_matcher(es.matcher, MatcherOptions{es.device, es.threads});
  batcher = std::make_unique<api::IdentifyBatcher>(
      es.max_batch, es.batch_window_ms,
      [this](const std::vector<ProbeFrames>& probes) { return match_probes(probes); });
}

api::IdentifyBatcher::BatchRun Engine::Impl::match_probes(const std::vector<ProbeFrames>& probes) {
  std::shared_lock<api::WriterFirstMutex> lock(match_mutex);
  api::IdentifyBatcher::BatchRun run;
  run.templates = current->index.size();
  if (run.templates == 0) {
    run.candidates.assign(probes.size(), {});
  } else {
    run.candidates = identify_batch_frames(*matcher, current->index, probes, identify);
  }
  return run;
}

Status Engine::Impl::count(Status s) {
  if (!s.ok()) ++failures;
  return s;
}

Engine::Engine(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Engine::~Engine() = default;

Status Engine::open(const std::string& gallery_path, const EngineSettings& settings,
                    std::unique_ptr<Engine>& out) {
  out.reset();
  std::unique_ptr<Impl> impl;
  const Status s = api::guarded([&] {
    if (gallery_path.empty()) throw Error(ErrorKind::kUsage, "the gallery path is empty");
    if (!settings.create && !std::filesystem::exists(gallery_path)) {
      throw Error(ErrorKind::kIo, "gallery '" + gallery_path + "' does not exist");
    }
    GalleryStore store =
        as_corrupt_gallery([&] { return GalleryStore::open(gallery_path, settings.create); });
    impl = std::make_unique<Impl>(std::move(store), settings);
    impl->seen_version = impl->store.data_version();  // before loading: a commit in between shows
    std::shared_ptr<const GalleryVersion> v =
        as_corrupt_gallery([&] { return load_version(impl->store, impl->needs_scans); });
    impl->publish(std::move(v));
  });
  if (s.ok()) out.reset(new Engine(std::move(impl)));
  return s;
}

namespace {

// The gallery version's calibration where the settings use it and it was measured with this
// engine's matcher (family), else nullptr.
const GalleryCalibration* applicable_calibration(const Engine::Impl& m, const GalleryVersion& v) {
  if (!m.settings.use_calibration || !v.calibration) return nullptr;
  return norms_apply(m.matcher->name(), v.calibration->matcher) ? &*v.calibration : nullptr;
}

}  // namespace

void Engine::Impl::refresh_checked() {
  as_corrupt_gallery([&] { refresh_if_changed(); });
}

PreparedProbe Engine::Impl::prepare(const Scan& probe, const std::string& name) {
  check_scan(probe, name, settings.max_points);
  return prepared([&] { return prepare_probe(probe, name, this->probe); });
}

void Engine::Impl::decide(const std::vector<Candidate>& all, std::size_t k, IdentifyResult& out) {
  const std::size_t n = k == 0 ? all.size() : std::min(k, all.size());
  out.candidates.clear();
  for (std::size_t i = 0; i < n; ++i) out.candidates.push_back(ranked(all[i]));
  const std::shared_ptr<const GalleryVersion> v = snapshot();  // alive while `c` is read
  const GalleryCalibration* c = applicable_calibration(*this, *v);
  if (c && !identify_calibration_applies(*c, identify.norm, identify.probe_norm)) c = nullptr;
  out.calibrated = c != nullptr;
  out.decision_threshold = c ? c->identify_threshold : settings.verify_threshold;
  // Uncalibrated, the verify threshold is on the top score's own scale.
  out.decision_score =
      c ? probe_normalised(all, identify.probe_norm)
        : (all.empty() ? std::numeric_limits<double>::quiet_NaN() : all.front().normalised_score);
  out.mate_found =
      std::isfinite(out.decision_score) && out.decision_score >= out.decision_threshold;
}

std::optional<Verification> Engine::Impl::verify_prepared(const ProbeFrames& frames,
                                                          const std::string& subject,
                                                          bool& calibrated) {
  std::shared_lock<api::WriterFirstMutex> lock(match_mutex);
  const auto& subjects = current->index.subjects;
  if (std::find(subjects.begin(), subjects.end(), subject) == subjects.end()) return std::nullopt;
  const GalleryCalibration* c = applicable_calibration(*this, *current);
  calibrated = c != nullptr;
  return mpuface::verify(*matcher, current->index, frames, subject,
                         c ? c->verify_threshold : settings.verify_threshold, identify.icp);
}

Status Engine::identify(const Scan& probe, std::size_t k, IdentifyResult& out,
                        const std::string& source_name) {
  const Clock::time_point t0 = Clock::now();
  Impl& m = *impl_;
  return m.count(api::guarded([&] {
    out = {};
    const PreparedProbe p = m.prepare(probe, source_name);
    out.prepare_ms = p.ms;
    out.quality = acquisition_quality(p);
    m.refresh_checked();
    out.frames = p.frames().size();
    api::BatchOutcome o = m.batcher->submit(p.frames());
    m.decide(o.candidates, k, out);
    out.templates = o.templates;
    out.batch_probes = o.batch_probes;
    out.queue_ms = o.queue_ms;
    out.match_ms = o.match_ms;
    out.total_ms = ms_since(t0);
    ++m.identifies;
  }));
}

Status Engine::verify(const Scan& probe, const std::string& subject, VerifyResult& out,
                      const std::string& source_name) {
  const Clock::time_point t0 = Clock::now();
  Impl& m = *impl_;
  return m.count(api::guarded([&] {
    out = {};
    const auto not_found = [&] {
      return api::StatusError(
          StatusCode::kNotFound,
          "subject '" + subject + "' is not in the gallery '" + m.store.path().string() + "'");
    };
    m.refresh_checked();
    const std::shared_ptr<const GalleryVersion> before = m.snapshot();  // alive while read
    const std::vector<std::string>& known = before->index.subjects;
    if (std::find(known.begin(), known.end(), subject) == known.end()) {
      throw not_found();  // before the probe's preparation
    }
    const PreparedProbe p = m.prepare(probe, source_name);
    m.refresh_checked();  // a change during the preparation
    const std::optional<Verification> v = m.verify_prepared(p.frames(), subject, out.calibrated);
    if (!v) throw not_found();  // removed meanwhile
    out.subject = subject;
    out.score = v->best.result.score;
    out.normalised_score = v->best.normalised_score;
    out.threshold = v->threshold;
    out.accepted = v->accepted;
    out.template_id = v->best.template_id;
    out.frames = p.frames().size();
    out.quality = acquisition_quality(p);
    out.total_ms = ms_since(t0);
    ++m.verifies;
  }));
}

std::size_t Engine::Impl::subject_count(const std::shared_ptr<const GalleryVersion>& v) {
  std::lock_guard<std::mutex> lock(count_mutex);
  if (counted.owner_before(v) || v.owner_before(counted)) {
    counted_subjects =
        std::set<std::string>(v->index.subjects.begin(), v->index.subjects.end()).size();
    counted = v;
  }
  return counted_subjects;
}

EngineStats Engine::stats() const {
  Impl& m = *impl_;
  EngineStats s;
  const std::shared_ptr<const GalleryVersion> v = m.snapshot();
  s.gallery = v->index.name;
  s.matcher = m.matcher->name();
  s.device = m.matcher->device();
  s.templates = v->index.size();
  s.subjects = m.subject_count(v);
  s.enrolls = m.enrolls;
  s.removes = m.removes;
  s.identifies = m.identifies;
  s.verifies = m.verifies;
  s.batches = m.batcher->batches();
  s.batched_probes = m.batcher->probes();
  s.failures = m.failures;
  return s;
}

Status Engine::check() const {
  Impl& m = *impl_;
  return api::guarded([&] {
    std::lock_guard<std::mutex> lock(m.write_mutex);
    const CheckReport r = m.store.check();
    if (r.ok()) return;
    std::string msg = "gallery '" + m.store.path().string() +
                      "': " + std::to_string(r.problems.size()) + " problem(s)";
    for (const std::string& p : r.problems) msg += "\n" + p;
    throw api::StatusError(StatusCode::kCorruptGallery, msg);
  });
}

}  // namespace mpuface
