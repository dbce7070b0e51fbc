#include "match/matcher.hpp"
#include "match/matchers.hpp"
#include "mpuface/error.hpp"

namespace mpuface {

std::unique_ptr<Matcher> make_matcher(const std::string& name) {
  if (name == "adaptive-cpu") return make_adaptive_cpu_matcher();
  if (name == "kdtree") return make_kdtree_matcher(true);
  if (name == "kdtree-point-to-point") return make_kdtree_matcher(false);
  throw Error(ErrorKind::kUsage, "unknown matcher '" + name +
                                     "' (known: adaptive-cpu, kdtree, kdtree-point-to-point)");
}

}  // namespace mpuface
