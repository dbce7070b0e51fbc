// kinect2 against real Kinect v2 face captures: the real captures' statistics script
// (capture_stats.py, beside their statistics in the shared data folder) on a few kinect2
// captures of sfm3448; every median must lie within the real captures' 10th-90th percentiles
// (docs/sensors.md has the full calibration).
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "synth/dataset.hpp"
#include "test_util.hpp"

namespace mpuface::synth {
namespace {

nlohmann::json read_json(const std::filesystem::path& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

TEST(SynthCalibration, Kinect2MediansWithinTheRealCaptures) {
  const std::filesystem::path shared(MPUFACE_SHARED_DATA);
  const std::filesystem::path real = shared / "realsensor" / "kinect2-faces-stats.json";
  const std::filesystem::path script = shared / "realsensor" / "capture_stats.py";
  const std::filesystem::path model = shared / "sfm3448";
  if (!std::filesystem::exists(real) || !std::filesystem::exists(script) ||
      !std::filesystem::exists(model / "model.json")) {
    GTEST_SKIP() << "the real Kinect v2 statistics and sfm3448 were not found under " << shared
                 << "; skipping";
  }
  if (std::system("/usr/bin/python3 -c 'import numpy, open3d' > /dev/null 2>&1") != 0) {
    GTEST_SKIP() << "/usr/bin/python3 with numpy and open3d (python3-open3d) is missing; skipping";
  }
  const auto dir = mpuface::testing::temp_dir("calibration");
  SynthSettings s;
  s.model = model.string();
  s.subjects = 6;
  s.seed = 1;
  s.preset = "kinect2";
  s.camera_frame = true;
  s.categories = {"frontal1", "frontal2", "sonrisa", "gesto"};
  s.out = dir / "scans";
  generate_dataset(s);
  const std::filesystem::path ours = dir / "stats.json";
  const std::string command = "/usr/bin/python3 '" + script.string() + "' '" + s.out.string() +
                              "' '" + ours.string() + "' > /dev/null";
  ASSERT_EQ(std::system(command.c_str()), 0) << command;
  const nlohmann::json r = read_json(real), o = read_json(ours);
  EXPECT_EQ(o.at("captures").get<int>(), 24);
  int fields = 0;
  for (const auto& [key, value] : r.items()) {
    if (!value.is_object()) continue;
    ++fields;
    const double median = o.at(key).at("median").get<double>();
    EXPECT_GE(median, value.at("p10").get<double>()) << key;
    EXPECT_LE(median, value.at("p90").get<double>()) << key;
  }
  EXPECT_EQ(fields, 10);
}

}  // namespace
}  // namespace mpuface::synth
