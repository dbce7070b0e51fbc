// Preset overrides (synth/dataset.hpp apply_preset_override): the keys dataset.json names, the
// per-category expression strengths they reach, and clear errors for bad assignments.
#include <gtest/gtest.h>

#include "mpuface/error.hpp"
#include "synth/dataset.hpp"

namespace mpuface::synth {
namespace {

TEST(SynthPreset, OverridesSetTheNamedNumbers) {
  Preset p = make_preset("gavabdb");
  apply_preset_override(p, "smile_strength=0.5");
  apply_preset_override(p, "hole_blobs=4");
  apply_preset_override(p, "noise_sigma_mm=0.25");
  apply_preset_override(p, "pose_spread_deg=7.5");
  EXPECT_FLOAT_EQ(p.smile_strength, 0.5f);
  EXPECT_FLOAT_EQ(p.laugh_strength, 1.0f);
  EXPECT_EQ(p.artefacts.hole_blobs, 4);
  EXPECT_FLOAT_EQ(p.artefacts.noise_sigma_mm, 0.25f);
  EXPECT_FLOAT_EQ(p.pose_spread_deg, 7.5f);
}

TEST(SynthPreset, BadOverridesSayWhatIsWrong) {
  Preset p = make_preset("clean");
  for (const char* bad : {"smile_strength", "=3", "smile_strength=", "smile_strength=-1",
                          "smile_strength=abc", "smile_strength=1x", "wobble=2"}) {
    try {
      apply_preset_override(p, bad);
      ADD_FAILURE() << bad << " was accepted";
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::kUsage) << bad;
      EXPECT_NE(std::string(e.what()).find(bad), std::string::npos) << e.what();
    }
  }
}

TEST(SynthPreset, CameraFieldsAndSwitches) {
  Preset p = make_preset("kinect2");
  EXPECT_FLOAT_EQ(p.depth.depth_step_mm, 4.0f);
  apply_preset_override(p, "depth_step_mm=0");
  apply_preset_override(p, "points_only=0");
  apply_preset_override(p, "crop_width_px=100");
  apply_preset_override(p, "wall_probability=1");
  EXPECT_FLOAT_EQ(p.depth.depth_step_mm, 0.0f);
  EXPECT_FALSE(p.points_only);
  EXPECT_EQ(p.depth.crop_width_px, 100);
  EXPECT_FLOAT_EQ(p.head.wall_probability, 1.0f);
  EXPECT_THROW(apply_preset_override(p, "points_only=2"), Error);
  // dataset.json's preset object names every key the overrides take.
  const nlohmann::json j = preset_json(p);
  for (const char* key : {"depth_step_mm", "points_only", "head_scene", "flying_probability",
                          "multipath_gain", "crop_height_px", "frontal2_deg", "noise_sigma_mm"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j.at("depth_step_mm").get<float>(), 0.0f);
  EXPECT_EQ(j.at("camera").at("width").get<int>(), 512);
}

TEST(SynthPreset, UnknownPresetsListThemAll) {
  try {
    make_preset("laser");
    ADD_FAILURE() << "accepted";
  } catch (const Error& e) {
    for (const char* name : kPresetNames) {
      EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
    }
  }
}

TEST(SynthPreset, SmileStrengthScalesOnlyTheSmile) {
  // Two datasets that differ only in smile_strength: the sonrisa weights halve, the gesto
  // weights do not move.
  auto weights = [](float smile) {
    SynthSettings s;
    s.subjects = 1;
    s.seed = 2;
    s.categories = {"sonrisa", "gesto"};
    s.out = std::filesystem::path(::testing::TempDir()) /
            ("mpuface_preset_" + std::to_string(static_cast<int>(smile * 10)));
    s.preset_overrides = {"smile_strength=" + std::to_string(smile)};
    const SynthReport r = generate_dataset(s);
    std::filesystem::remove_all(s.out);
    return r.manifest;
  };
  const Manifest full = weights(1.0f), half = weights(0.5f);
  ASSERT_EQ(full.entries.size(), 2u);
  double smile_full = 0, smile_half = 0;
  for (const auto& [name, w] : full.entries[0].expression) smile_full += w;
  for (const auto& [name, w] : half.entries[0].expression) smile_half += w;
  EXPECT_GT(smile_full, 0.5);
  EXPECT_NEAR(smile_half, 0.5 * smile_full, 1e-5);
  EXPECT_EQ(full.entries[1].expression, half.entries[1].expression);
}

}  // namespace
}  // namespace mpuface::synth
