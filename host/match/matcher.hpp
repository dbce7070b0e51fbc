// Matchers: one interface over the adaptive (SDF) correspondences and the baselines.
// A probe is a point set with normals in the canonical frame, cropped to the upper face; a
// gallery item is what enrollment stored for one template: the baked grid and the registered
// (cropped, canonical) scan with its mesh.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "bake/template.hpp"
#include "mpuface/scan.hpp"
#include "registration/icp.hpp"

namespace mpuface {

struct GalleryItem {
  const Template* tmpl = nullptr;  // adaptive matchers
  const Scan* scan = nullptr;      // baselines (points, normals, triangles)
};

// One (probe, gallery item) pair of a batch, aligned from `initial` (probe -> template frame).
struct MatchPair {
  std::size_t probe = 0;  // index into the batch's probes
  std::size_t item = 0;   // index into the prepared gallery
  Eigen::Isometry3d initial = Eigen::Isometry3d::Identity();
};

struct MatcherOptions {
  std::string device;  // OpenCL device spec for "adaptive" (cl::select_device); empty = default
  int threads = 0;     // OpenMP threads of a batch for the CPU matchers; 0 = the OpenMP default
};

class Matcher {
 public:
  virtual ~Matcher() = default;
  virtual std::string name() const = 0;
  // Where it runs, for reports and the service's metrics: the OpenCL platform and device for
  // "adaptive", "host CPU (OpenMP)" for the others.
  virtual std::string device() const { return "host CPU (OpenMP)"; }
  // Bytes of the gallery as the matcher holds it after prepare(): the device buffers of the
  // OpenCL matcher; 0 where the matcher reads the templates in place.
  virtual std::size_t gallery_bytes() const { return 0; }
  // Builds per-item acceleration structures (kd-tree, BVH); called once per gallery item.
  virtual void prepare(const std::vector<GalleryItem>& gallery) = 0;
  // A matcher that keeps nothing of the templates but its own copy (the OpenCL matcher's device
  // arena) can be prepared from a source of templates instead: `template_at(i)` is called for
  // items 0 .. count - 1, possibly more than once each and from several threads at once (it
  // must be thread-safe), and nothing of what it returns is kept, so the caller never holds the
  // whole gallery's host copies. The others throw Error(kInternal): check streams_templates().
  virtual bool streams_templates() const { return false; }
  virtual void prepare_streamed(std::size_t count,
                                const std::function<Template(std::size_t)>& template_at);
  // One (probe, gallery item) pair from `initial`.
  virtual MatchResult match(const Scan& probe, std::size_t item, const Eigen::Isometry3d& initial,
                            const IcpSettings& settings) const = 0;
  // Many pairs at once (1:N identification, many probes). The default runs match() for each
  // pair, pairs in parallel (OpenMP, one thread a pair); the OpenCL matcher overrides it with one
  // launch. Results are in pair order and do not depend on the thread count.
  virtual std::vector<MatchResult> match_batch(const std::vector<const Scan*>& probes,
                                               const std::vector<MatchPair>& pairs,
                                               const IcpSettings& settings) const;

  // OpenMP threads of match_batch's parallel loop (0 = the OpenMP default); passed to the loop
  // itself (num_threads), never set for the whole process.
  void set_threads(int threads) { threads_ = threads; }
  int threads() const { return threads_; }

 private:
  int threads_ = 0;
};

// The matcher table: one row a matcher. `needs_scans`: it matches against the registered gallery
// scans (the baselines), not only the templates ("adaptive", "adaptive-cpu"), so a gallery for it
// is loaded with its scans. `whole_face`: it works on whole faces ("kdtree-classic", the papers'
// classic ICP) rather than on the upper-face crops of the templates, so its probes are prepared
// with ProbeSettings::upper_face_only off and its gallery scans are the whole canonical faces.
// `in_engine`: offered by the library API and the service. `prepare_raw`: set for a matcher that
// takes the raw captures (scanner frame, no landmarks: "kdtree-centroid", the naive peer), so
// its probes and gallery scans are the files as read, each through prepare_raw(scan, name)
// instead of prepare_probe and enrollment's registered scans (the templates are not used).
struct MatcherInfo {
  std::string_view name;
  std::unique_ptr<Matcher> (*make)(const MatcherOptions& options);
  bool needs_scans = false;
  bool whole_face = false;
  bool in_engine = false;
  Scan (*prepare_raw)(const Scan& raw, const std::string& name) = nullptr;
};
const std::vector<MatcherInfo>& matcher_table();
// The row of `name`; Error(kUsage) listing the known names for an unknown one.
const MatcherInfo& matcher_info(const std::string& name);

// A matcher of the table by name, with options.threads set (Error(kUsage) for unknown names).
std::unique_ptr<Matcher> make_matcher(const std::string& name, const MatcherOptions& options = {});
// The table's names, in its order (the order the harness lists them); `engine_only`: only the
// Engine's.
std::vector<std::string> matcher_names(bool engine_only = false);
bool matcher_needs_scans(const std::string& matcher_name);
bool matcher_whole_face(const std::string& matcher_name);
bool matcher_raw_scans(const std::string& matcher_name);  // MatcherInfo::prepare_raw is set

}  // namespace mpuface
