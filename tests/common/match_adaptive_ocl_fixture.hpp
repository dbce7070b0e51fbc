// Shared by the "adaptive" (OpenCL) tests: templates of the built-in synthetic face (built once
// per process), the devices, the kernel variants and matchers under test, and probe helpers.
#pragma once

#include <algorithm>
#include <map>
#include <memory>
#include <numbers>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#include "cl/devices.hpp"
#include "enroll/enroll.hpp"
#include "geometry/preprocess.hpp"
#include "match/adaptive_ocl.hpp"
#include "match/matchers.hpp"
#include "mpuface/error.hpp"
#include "synth/capture.hpp"

namespace mpuface::ocl_test {

inline constexpr int kSubjects = 3;
inline constexpr std::uint64_t kSeed = 9;

inline const std::vector<EnrollResult>& enrolled() {
  static const std::vector<EnrollResult> all = [] {
    const synth::FaceModel model = synth::subdivide(synth::builtin_face_model());
    std::vector<EnrollResult> v;
    for (int s = 1; s <= kSubjects; ++s) {
      const Scan scan =
          synth::capture_scan(model, synth::make_preset("gavabdb"), kSeed, s, "frontal1").scan;
      v.push_back(build_template(scan, "frontal1.ply", 0));
    }
    return v;
  }();
  return all;
}

inline std::vector<GalleryItem> gallery() {
  std::vector<GalleryItem> items;
  for (const EnrollResult& e : enrolled()) items.push_back({&e.tmpl, &e.registered});
  return items;
}

inline std::vector<cl::DeviceInfo> devices() {
  try {
    return cl::list_devices();
  } catch (const Error&) {
    return {};  // no OpenCL platform: nothing to test here
  }
}

// The kernel variants every test runs: the device's default; one-point work-items with a
// reduction tree (a GPU's shape); 4-lane work-items with a tree and 2 blocks in flight; one
// 8-lane work-item with 4 blocks.
inline const std::vector<OclIcpTuning>& tunings() {
  static const std::vector<OclIcpTuning> t = {{0, 0, 0}, {64, 1, 0}, {4, 4, 2}, {1, 8, 4}};
  return t;
}

inline std::string label(const cl::DeviceInfo& device, const OclIcpTuning& t) {
  return device.name + " (local " + std::to_string(t.local_size) + ", lanes " +
         std::to_string(t.lanes) + ", blocks " + std::to_string(t.blocks) + ")";
}

// One matcher per device and tuning, prepared with the whole gallery, for the whole process.
inline const Matcher& ocl(const cl::DeviceInfo& device, const OclIcpTuning& t = {}) {
  static std::map<std::tuple<int, int, int, int>, std::unique_ptr<Matcher>> matchers;
  auto& m = matchers[{device.index, t.local_size, t.lanes, t.blocks}];
  if (!m) {
    m = make_adaptive_ocl_matcher(MatcherOptions{std::to_string(device.index), 0}, t);
    m->prepare(gallery());
  }
  return *m;
}

inline const Matcher& cpu() {
  static const std::unique_ptr<Matcher> m = [] {
    auto x = make_adaptive_cpu_matcher();
    x->prepare(gallery());
    return x;
  }();
  return *m;
}

inline Scan subsample(const Scan& s, std::size_t target = 2500) {
  return subsample_stride(s, target);
}

// A random rigid motion: angle up to `degrees` about a random axis, up to `mm` along a random
// direction.
inline Eigen::Isometry3d random_offset(std::mt19937& rng, double degrees, double mm) {
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const Eigen::Vector3d axis = Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized();
  const Eigen::Vector3d dir = Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized();
  Eigen::Isometry3d m = Eigen::Isometry3d::Identity();
  m.linear() = Eigen::AngleAxisd(unit(rng) * degrees * std::numbers::pi / 180, axis).matrix();
  m.translation() = unit(rng) * mm * dir;
  return m;
}

}  // namespace mpuface::ocl_test
