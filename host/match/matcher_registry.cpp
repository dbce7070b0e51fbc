#include <omp.h>

#include "match/matcher.hpp"
#include "match/matchers.hpp"
#include "mpuface/error.hpp"

namespace mpuface {

std::vector<std::string> matcher_names() {
  return {"adaptive",       "adaptive-cpu",   "kdtree",    "kdtree-point-to-point",
          "kdtree-classic", "embree-closest", "embree-ray"};
}

std::unique_ptr<Matcher> make_matcher(const std::string& name, const MatcherOptions& options) {
  if (options.threads > 0) omp_set_num_threads(options.threads);
  if (name == "adaptive") return make_adaptive_ocl_matcher(options);
  if (name == "adaptive-cpu") return make_adaptive_cpu_matcher();
  if (name == "kdtree") return make_kdtree_matcher(true);
  if (name == "kdtree-point-to-point") return make_kdtree_matcher(false);
  if (name == "kdtree-classic") return make_kdtree_classic_matcher();
  if (name == "embree-closest") return make_embree_matcher(false);
  if (name == "embree-ray") return make_embree_matcher(true);
  std::string known;
  for (const std::string& n : matcher_names()) known += (known.empty() ? "" : ", ") + n;
  throw Error(ErrorKind::kUsage, "unknown matcher '" + name + "' (known: " + known + ")");
}

}  // namespace mpuface
