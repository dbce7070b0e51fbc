// The matcher table: every matcher's name, factory and needs, in one place (matcher.hpp).
#include "match/matcher.hpp"
#include "match/matchers.hpp"
#include "mpuface/error.hpp"

namespace mpuface {

namespace {

std::unique_ptr<Matcher> with_threads(std::unique_ptr<Matcher> m, const MatcherOptions& o) {
  m->set_threads(o.threads);
  return m;
}

}  // namespace

const std::vector<MatcherInfo>& matcher_table() {
  // name, factory, needs registered scans, whole faces, offered by the Engine (library / service)
  static const std::vector<MatcherInfo> table = {
      {"adaptive", [](const MatcherOptions& o) { return make_adaptive_ocl_matcher(o); }, false,
       false, true},
      {"adaptive-cpu", [](const MatcherOptions&) { return make_adaptive_cpu_matcher(); }, false,
       false, true},
      {"kdtree", [](const MatcherOptions&) { return make_kdtree_matcher(true); }, true, false,
       true},
      {"kdtree-point-to-point", [](const MatcherOptions&) { return make_kdtree_matcher(false); },
       true, false, false},
      {"kdtree-classic", [](const MatcherOptions&) { return make_kdtree_classic_matcher(); }, true,
       true, false},
      {"embree-closest", [](const MatcherOptions&) { return make_embree_matcher(false); }, true,
       false, true},
      {"embree-ray", [](const MatcherOptions&) { return make_embree_matcher(true); }, true, false,
       true},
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

}  // namespace mpuface
