// The Engine's gallery versions: loading, switching, enroll and remove (engine_impl.hpp).
#include <chrono>

#include "api/engine_impl.hpp"
#include "api/status.hpp"
#include "core/clock.hpp"
#include "enroll/cohort.hpp"
#include "mpuface/error.hpp"
#include "store/gallery_load.hpp"

namespace mpuface {

namespace {

// Scan bytes in a canonical order, hashed as the template's source hash (what the CLI takes from
// the file's bytes): the same points give the same hash.
std::uint64_t scan_hash(const Scan& scan) {
  const auto bytes = [](const auto& v) {
    return std::string_view(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(v.front()));
  };
  std::uint64_t h = fnv1a64(scan.points.empty() ? std::string_view() : bytes(scan.points));
  if (!scan.normals.empty()) h ^= fnv1a64(bytes(scan.normals)) * 0x9e3779b97f4a7c15ull;
  return h;
}

void check_subject(const std::string& subject) {
  if (subject.empty()) throw Error(ErrorKind::kUsage, "the subject id is empty");
  if (subject.size() > 256) throw Error(ErrorKind::kUsage, "the subject id is over 256 bytes");
  for (const char c : subject) {
    if (static_cast<unsigned char>(c) < 0x20) {
      throw Error(ErrorKind::kUsage, "the subject id holds a control character");
    }
  }
}

}  // namespace

std::vector<GalleryItem> GalleryVersion::items() const {
  std::vector<GalleryItem> out(templates.size());
  for (std::size_t i = 0; i < templates.size(); ++i) {
    out[i].tmpl = templates[i].get();
    if (i < scans.size()) out[i].scan = scans[i].get();
  }
  return out;
}

std::shared_ptr<const GalleryVersion> load_version(const GalleryStore& store, bool with_scans) {
  LoadedGallery g = load_gallery(store, with_scans);
  auto v = std::make_shared<GalleryVersion>();
  for (Template& t : g.templates) v->templates.push_back(std::make_shared<Template>(std::move(t)));
  for (Scan& s : g.scans) v->scans.push_back(std::make_shared<Scan>(std::move(s)));
  g.templates.clear();
  g.scans.clear();
  v->index = std::move(g);
  v->calibration = store.calibration();
  return v;
}

void Engine::Impl::publish(std::shared_ptr<const GalleryVersion> next) {
  std::unique_lock<api::WriterFirstMutex> lock(match_mutex);
  matcher->prepare(next->items());
  current = std::move(next);
}

void Engine::Impl::refresh_if_changed() {
  std::lock_guard<std::mutex> lock(write_mutex);
  const std::int64_t v = store.data_version();
  if (v == seen_version) return;
  publish(load_version(store, needs_scans));
  seen_version = v;
}

std::shared_ptr<const GalleryVersion> Engine::Impl::snapshot() {
  std::shared_lock<api::WriterFirstMutex> lock(match_mutex);
  return current;
}

EnrollResult Engine::Impl::build_enrollment(const Scan& scan, const std::string& subject,
                                            const std::string& name) {
  check_subject(subject);
  check_scan(scan, name, settings.max_points);
  // The expensive part, in the calling thread, in parallel with identifies and other enrolls.
  return prepared([&] { return build_template(scan, name, scan_hash(scan), enroll); });
}

Enrollment Engine::Impl::commit_enrollment(EnrollResult r, const std::string& subject,
                                           const std::string& name) {
  // Its statistics against the gallery's cohort (a cohort's worth of matches, outside the
  // lock), stored with it.
  std::optional<CohortScorer> scorer;
  {
    std::lock_guard<std::mutex> lock(write_mutex);
    scorer.emplace(store, MatcherOptions{settings.device, settings.threads}, identify.icp);
  }
  const std::optional<CohortStats> norm = scorer->stats(r.tmpl, subject);
  std::lock_guard<std::mutex> lock(write_mutex);
  const std::int64_t id = store.enroll(subject, r.tmpl, r.registered, r.quality, false, norm);
  auto next = std::make_shared<GalleryVersion>(*snapshot());
  if (!next->index.norms.empty()) next->index.norms.push_back(norm.value_or(CohortStats{}));
  next->index.subjects.push_back(subject);
  next->index.template_ids.push_back(id);
  next->index.sources.push_back(name);
  next->templates.push_back(std::make_shared<Template>(std::move(r.tmpl)));
  if (needs_scans) next->scans.push_back(std::make_shared<Scan>(std::move(r.registered)));
  publish(std::move(next));
  ++enrolls;
  Enrollment out;
  out.template_id = id;
  out.landmarks = landmark_method_name(r.landmarks);
  out.quality = r.quality;
  return out;
}

Status Engine::enroll(const Scan& scan, const std::string& subject, Enrollment& out,
                      const std::string& source_name) {
  const auto t0 = std::chrono::steady_clock::now();
  Impl& m = *impl_;
  return m.count(api::guarded([&] {
    out = m.commit_enrollment(m.build_enrollment(scan, subject, source_name), subject, source_name);
    out.ms = ms_since(t0);
  }));
}

Status Engine::templates(std::vector<TemplateInfo>& out) const {
  Impl& m = *impl_;
  return api::guarded([&] {
    out.clear();
    std::lock_guard<std::mutex> lock(m.write_mutex);
    for (TemplateRow& row : m.store.templates()) {
      out.push_back({row.id, std::move(row.subject), std::move(row.source_name),
                     std::move(row.created), std::move(row.quality)});
    }
  });
}

Status Engine::remove(const std::string& subject, std::size_t* templates_removed) {
  Impl& m = *impl_;
  return m.count(api::guarded([&] {
    check_subject(subject);
    std::lock_guard<std::mutex> lock(m.write_mutex);
    const std::size_t removed = m.store.remove_subject(subject);
    if (templates_removed) *templates_removed = removed;
    if (removed == 0) {
      throw api::StatusError(
          StatusCode::kNotFound,
          "subject '" + subject + "' is not in the gallery '" + m.store.path().string() + "'");
    }
    const std::shared_ptr<const GalleryVersion> cur = m.snapshot();
    auto next = std::make_shared<GalleryVersion>();
    next->index.name = cur->index.name;
    next->index.norm_scale = cur->index.norm_scale;
    next->index.norm_matcher = cur->index.norm_matcher;
    for (std::size_t i = 0; i < cur->index.size(); ++i) {
      if (cur->index.subjects[i] == subject) continue;
      if (i < cur->index.norms.size()) next->index.norms.push_back(cur->index.norms[i]);
      next->index.subjects.push_back(cur->index.subjects[i]);
      next->index.template_ids.push_back(cur->index.template_ids[i]);
      next->index.sources.push_back(cur->index.sources[i]);
      next->templates.push_back(cur->templates[i]);
      if (i < cur->scans.size()) next->scans.push_back(cur->scans[i]);
    }
    m.publish(std::move(next));
    ++m.removes;
  }));
}

}  // namespace mpuface
