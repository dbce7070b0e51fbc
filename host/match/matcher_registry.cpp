// The matcher table: every matcher's name, factory and needs, in one place (matcher.hpp).
#include "match/kdtree_centroid.hpp"
#include "match/matcher.hpp"
#include "match/matchers.hpp"
#include "mpuface/error.hpp"

namespace mpuface {

namespace {

std::unique_ptr<Matcher> with_threads(std::unique_ptr<Matcher> m, const MatcherOptions& o) {
  m->set_threads(o.threads);
  return m;
}

Scan prepare_centroid_raw(const Scan& raw, const std::string& name) {
  return prepare_centroid_scan(raw, name);
}

}  // namespace

const std::vector<MatcherInfo>& matcher_table() {
  // name, factory, needs registered scans, whole faces, offered by the Engine (library / service),
  // the preparation of raw captures (raw-scan matchers only)
  static const std::vector<MatcherInfo> table = {
      {"adaptive", [](const MatcherOptions& o) { return make_adaptive_ocl_matcher(o); }, false,
       false, true, nullptr},
      {"adaptive-cpu", [](const MatcherOptions&) { return make_adaptive_cpu_matcher(); }, false,
       false, true, nullptr},
      {"kdtree", [](const MatcherOptions&) { return make_kdtree_matcher(true); }, true, false, true,
       nullptr},
      {"kdtree-point-to-point", [](const MatcherOptions&) { return make_kdtree_matcher(false); },
       true, false, false, nullptr},
      {"kdtree-classic", [](const MatcherOptions&) { return make_kdtree_classic_matcher(); }, true,
       true, false, nullptr},
      {"embree-closest", [](const MatcherOptions&) { return make_embree_matcher(false); }, true,
       false, true, nullptr},
      {"embree-ray", [](const MatcherOptions&) { return make_embree_matcher(true); }, true, false,
       true, nullptr},
      {"kdtree-centroid", [](const MatcherOptions&) { return make_kdtree_centroid_matcher(); },
       true, false, false, prepare_centroid_raw},
  };
  return table;
}

std::vector<std::string> matcher_names(bool engine_only) {
  std::vector<std::string> names;
  for (const MatcherInfo& m : matcher_table()) {
    if (!engine_only || m.in_engine) names.emplace_back(m.name);
  }
  return names;
}

const MatcherInfo& matcher_info(const std::string& name) {
  for (const MatcherInfo& m : matcher_table()) {
    if (m.name == name) return m;
  }
  std::string known;
  for (const std::string& n : matcher_names()) known += (known.empty() ? "" : ", ") + n;
  throw Error(ErrorKind::kUsage, "unknown matcher '" + name + "' (known: " + known + ")");
}

std::unique_ptr<Matcher> make_matcher(const std::string& name, const MatcherOptions& options) {
  return with_threads(matcher_info(name).make(options), options);
}

bool matcher_needs_scans(const std::string& matcher_name) {
  return matcher_info(matcher_name).needs_scans;
}

bool matcher_whole_face(const std::string& matcher_name) {
  return matcher_info(matcher_name).whole_face;
}

bool matcher_raw_scans(const std::string& matcher_name) {
  return matcher_info(matcher_name).prepare_raw != nullptr;
}

}  // namespace mpuface
