// "adaptive": Hu & Liu's adaptive ICP (Sect. 2.3, y = p - f(p) n, eq. 6) with Ben Amor's
// trimming and deviation statistics, on an OpenCL device: the gallery's templates live in one
// device arena (uploaded by prepare), and a batch of pairs runs its whole ICP loop in one launch
// of kernels/icp_batch.cl, a work-group a pair (adaptive_ocl_batch.cpp). The algorithm is
// adaptive-cpu's (adaptive_cpu.cpp + icp.cpp), computed in float; the oracle tests compare them.
//
// Thread safety: one matcher owns one in-order queue and kernel object whose arguments are set
// per launch, so concurrent match_batch calls are serialised by a mutex.
#include <mutex>
#include <string>

#include "cl/devices.hpp"
#include "match/adaptive_ocl.hpp"
#include "match/matchers.hpp"
#include "mpuface/error.hpp"

namespace mpuface {
namespace {

class AdaptiveOclMatcher final : public Matcher {
 public:
  AdaptiveOclMatcher(const MatcherOptions& options, const OclIcpTuning& tuning)
      : runtime_(cl::select_device(options.device)), kernel_(runtime_, tuning) {}

  std::string name() const override { return "adaptive"; }
  std::size_t gallery_bytes() const override { return arena_.bytes(); }
  std::string device() const override {
    return runtime_.device().platform + ": " + runtime_.device().name;
  }

  void prepare(const std::vector<GalleryItem>& gallery) override {
    std::vector<const TemplateGrid*> grids(gallery.size());
    for (std::size_t i = 0; i < gallery.size(); ++i) {
      if (!gallery[i].tmpl) {
        throw Error(ErrorKind::kUsage,
                    "adaptive: gallery item " + std::to_string(i) + " has no template");
      }
      grids[i] = &gallery[i].tmpl->grid;
    }
    std::lock_guard<std::mutex> lock(mutex_);
    // Release the old buffers before the new upload (a gallery can take gigabytes); if the
    // upload fails, the matcher is left with an empty gallery.
    arena_ = OclTemplateArena();
    arena_ = OclTemplateArena(runtime_, grids);
  }

  bool streams_templates() const override { return true; }
  void prepare_streamed(std::size_t count,
                        const std::function<Template(std::size_t)>& template_at) override {
    std::lock_guard<std::mutex> lock(mutex_);
    arena_ = OclTemplateArena();
    arena_ = OclTemplateArena(runtime_, count, template_at);
  }

  MatchResult match(const Scan& probe, std::size_t item, const Eigen::Isometry3d& initial,
                    const IcpSettings& settings) const override {
    return match_batch({&probe}, {MatchPair{0, item, initial}}, settings).front();
  }

  std::vector<MatchResult> match_batch(const std::vector<const Scan*>& probes,
                                       const std::vector<MatchPair>& pairs,
                                       const IcpSettings& settings) const override {
    std::lock_guard<std::mutex> lock(mutex_);
    for (std::size_t i = 0; i < pairs.size(); ++i) {
      const MatchPair& pair = pairs[i];
      if (pair.probe >= probes.size() || !probes[pair.probe]) {
        throw Error(ErrorKind::kUsage, "adaptive: pair " + std::to_string(i) + " names probe " +
                                           std::to_string(pair.probe) + " of " +
                                           std::to_string(probes.size()));
      }
      if (pair.item >= arena_.size()) {
        throw Error(ErrorKind::kUsage, "adaptive: pair " + std::to_string(i) +
                                           " names gallery item " + std::to_string(pair.item) +
                                           " out of range (" + std::to_string(arena_.size()) +
                                           " prepared)");
      }
      const Scan& probe = *probes[pair.probe];
      if (settings.normal == CorrespondenceNormal::kProbeNormal && !probe.has_normals() &&
          !probe.empty()) {
        throw Error(ErrorKind::kUsage, "adaptive: probe-normal correspondences need normals");
      }
    }
    return kernel_.run(arena_, probes, pairs, settings);
  }

 private:
  cl::Runtime runtime_;
  OclIcpKernel kernel_;
  OclTemplateArena arena_;
  mutable std::mutex mutex_;
};

}  // namespace

std::unique_ptr<Matcher> make_adaptive_ocl_matcher(const MatcherOptions& options,
                                                   const OclIcpTuning& tuning) {
  return std::make_unique<AdaptiveOclMatcher>(options, tuning);
}

std::unique_ptr<Matcher> make_adaptive_ocl_matcher(const MatcherOptions& options) {
  return make_adaptive_ocl_matcher(options, OclIcpTuning{});
}

}  // namespace mpuface
