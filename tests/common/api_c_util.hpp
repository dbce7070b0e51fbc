// Helpers of the C ABI tests (api_c_test.cpp, api_c_input_test.cpp): built-in faces as PLY bytes
// or arrays, a per-process temp folder, engines on fresh galleries.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "mpuface/mpuface.h"
#include "mpuface/scan_io.hpp"
#include "synth/capture.hpp"

namespace mpuface::testing {

// Subject N's built-in capture in `category` (seed 7).
inline Scan face_scan(int subject, const std::string& category) {
  static const synth::FaceModel model = synth::subdivide(synth::builtin_face_model());
  return synth::capture_scan(model, synth::make_preset("gavabdb"), 7, subject, category).scan;
}

inline std::string face_ply(int subject, const std::string& category) {
  return format_scan(face_scan(subject, category), ScanFormat::kPly);
}

// x, y, z of every point, as the points variants take them.
inline std::vector<float> flat(const std::vector<Eigen::Vector3f>& v) {
  std::vector<float> out;
  for (const Eigen::Vector3f& p : v) out.insert(out.end(), {p.x(), p.y(), p.z()});
  return out;
}

// A file in this process's temp folder, removed with it when the process ends.
inline std::string temp_path(const std::string& name) {
  static const std::filesystem::path dir = [] {
    const auto d =
        std::filesystem::path(::testing::TempDir()) / ("mpuface_api_c_" + std::to_string(getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  struct Cleanup {
    ~Cleanup() {
      std::error_code ec;
      std::filesystem::remove_all(dir, ec);
    }
  };
  static const Cleanup cleanup;
  return (dir / name).string();
}

// An engine on a fresh gallery; kdtree keeps the tests that match little off the OpenCL build.
inline mpuface_engine* open_engine(const std::string& name, const char* matcher = "kdtree") {
  mpuface_settings s;
  mpuface_settings_init(&s);
  s.matcher = matcher;
  mpuface_engine* e = nullptr;
  EXPECT_EQ(mpuface_open(temp_path(name).c_str(), &s, &e), MPUFACE_OK) << mpuface_last_error();
  return e;
}

inline std::string last_error() {
  return mpuface_last_error();
}

}  // namespace mpuface::testing
