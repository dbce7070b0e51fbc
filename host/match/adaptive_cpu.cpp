// "adaptive-cpu": Hu & Liu's adaptive ICP with correspondences from the gallery face's implicit,
// read from the baked template with the C++ sampler (gallery/bake/sampler.cpp). It is the oracle
// of the OpenCL matcher: the same sampler, the same correspondence and the shared loop (icp.cpp).
//
// Thread safety: run_icp calls the correspondence from OpenMP threads; it only reads the
// template grid (sample() takes it by const reference and keeps no state), so it is safe.
#include <cmath>
#include <string>

#include "bake/bake.hpp"
#include "match/matchers.hpp"
#include "mpuface/error.hpp"

namespace mpuface {
namespace {

// Correspondence for a transformed probe point p with (transformed) probe normal pn:
//   f = f(p) from the trilinear template, n = grad f / |grad f| (or the probe normal),
//   y = p - f(p) n          (Hu & Liu 2013, eq. 6: p projected onto the zero set along n),
// and the point-to-plane term uses the same n, so its residual (p - y) . n is f(p).
Correspondence correspond_sdf(const TemplateGrid& grid, const Eigen::Vector3d& p,
                              const Eigen::Vector3d& pn, CorrespondenceNormal mode) {
  Correspondence c;
  const TemplateSample s = sample(grid, p.cast<float>());
  if (!s.valid) return c;  // outside the band, or a hole of the template
  Eigen::Vector3d n;
  if (mode == CorrespondenceNormal::kSdfGradient) {
    n = s.gradient.cast<double>();
  } else {
    n = pn;
  }
  const double len = n.norm();
  if (!(len > 1e-6)) return c;  // a flat (saturated) field or a probe without normals
  n /= len;
  const double f = s.value;
  c.distance = f;
  c.normal = n;
  c.target = p - f * n;  // eq. 6
  c.valid = true;
  return c;
}

class AdaptiveCpuMatcher final : public Matcher {
 public:
  std::string name() const override { return "adaptive-cpu"; }

  void prepare(const std::vector<GalleryItem>& gallery) override {
    for (std::size_t i = 0; i < gallery.size(); ++i) {
      if (!gallery[i].tmpl) {
        throw Error(ErrorKind::kUsage,
                    "adaptive-cpu: gallery item " + std::to_string(i) + " has no template");
      }
    }
    gallery_ = gallery;  // nothing to build: the template grid is the acceleration structure
  }

  MatchResult match(const Scan& probe, std::size_t item, const Eigen::Isometry3d& initial,
                    const IcpSettings& settings) const override {
    if (item >= gallery_.size()) {
      throw Error(ErrorKind::kUsage, "adaptive-cpu: gallery item " + std::to_string(item) +
                                         " out of range (" + std::to_string(gallery_.size()) +
                                         " prepared)");
    }
    if (settings.normal == CorrespondenceNormal::kProbeNormal && !probe.has_normals() &&
        !probe.empty()) {
      throw Error(ErrorKind::kUsage, "adaptive-cpu: probe-normal correspondences need normals");
    }
    const TemplateGrid& grid = gallery_[item].tmpl->grid;
    const CorrespondenceNormal mode = settings.normal;
    const CorrespondenceFn fn = [&grid, mode](const Eigen::Vector3d& p, const Eigen::Vector3d& n) {
      return correspond_sdf(grid, p, n, mode);
    };
    return run_icp(probe.points, probe.normals, fn, initial, settings);
  }

 private:
  std::vector<GalleryItem> gallery_;
};

}  // namespace

std::unique_ptr<Matcher> make_adaptive_cpu_matcher() {
  return std::make_unique<AdaptiveCpuMatcher>();
}

}  // namespace mpuface
