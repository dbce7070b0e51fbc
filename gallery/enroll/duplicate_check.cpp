#include "enroll/duplicate_check.hpp"

#include "face/probe.hpp"
#include "geometry/preprocess.hpp"
#include "identify/identify.hpp"
#include "store/gallery_load.hpp"

namespace mpuface {

std::vector<DuplicateIdentity> find_duplicate_identities(const GalleryStore& store,
                                                         const EnrollBatchReport& report,
                                                         const std::set<std::string>& existing,
                                                         const DuplicateCheckSettings& s) {
  std::vector<const EnrolledTemplate*> fresh;
  for (const EnrolledTemplate& t : report.enrolled) {
    if (!existing.count(t.job.subject)) fresh.push_back(&t);
  }
  std::vector<DuplicateIdentity> found;
  if (fresh.empty()) return found;
  const LoadedGallery gallery = load_gallery(store, false);
  if (gallery.size() < 2) return found;
  const std::unique_ptr<Matcher> matcher = make_matcher(s.matcher, MatcherOptions{s.device, 0});
  matcher->prepare(gallery.items());
  IdentifySettings id;
  id.top_k = 0;
  id.per_subject = true;
  for (const EnrolledTemplate* t : fresh) {
    // The enrolled scan as a probe: its canonical upper face at the probes' spacing.
    const Scan probe = resample_uniform(store.load_scan(t->id), ProbeSettings{}.spacing_mm);
    for (const Candidate& c : identify(*matcher, gallery, probe, id)) {
      if (c.subject == t->job.subject) continue;
      if (c.result.score >= s.threshold) {
        found.push_back({t->job.subject, t->id, c.subject, c.template_id, c.result.score});
      }
      break;  // candidates are ranked: the best other subject decides
    }
  }
  return found;
}

}  // namespace mpuface
