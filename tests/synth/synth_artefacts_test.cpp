// Scan artefacts (noise, holes, spikes, dropout; determinism) and geometry artefacts.
#include <cmath>

#include <gtest/gtest.h>
#include <omp.h>

#include "synth/scanner.hpp"
#include "synth_test_meshes.hpp"
#include "test_util.hpp"

namespace mpuface::synth {
namespace {

using mpuface::testing::icosphere;
using mpuface::testing::plane;

constexpr float kRadius = 50.0f;

const RangeImage& sphere_image() {
  static const RangeImage image = cast_range_image(icosphere(kRadius, 5), CameraSettings{});
  return image;
}

int count_valid(const RangeImage& image) {
  int n = 0;
  for (const std::uint8_t v : image.valid) n += v;
  return n;
}

TEST(SynthArtefacts, NoiseAlongTheRay) {
  RangeImage image = sphere_image();
  ArtefactSettings settings;
  settings.noise_sigma_mm = 0.3f;
  apply_artefacts(image, {}, settings, 42);
  EXPECT_EQ(count_valid(image), count_valid(sphere_image()));
  double sum = 0, sum2 = 0;
  int n = 0;
  for (int i = 0; i < image.width * image.height; ++i) {
    if (!image.valid[i] || -image.normal[i].dot(image.direction[i]) < 0.95f) continue;
    EXPECT_EQ(image.origin[i], sphere_image().origin[i]);
    const double r = image.point(i).norm() - kRadius;
    sum += r;
    sum2 += r * r;
    ++n;
  }
  ASSERT_GT(n, 1000);
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 0.0, 0.03);
  EXPECT_NEAR(sd, 0.3, 0.15 * 0.3);
}

TEST(SynthArtefacts, DeterministicForSeedAndThreadCount) {
  ArtefactSettings settings;
  settings.noise_sigma_mm = 0.2f;
  settings.grazing_dropout = 0.5f;
  settings.hole_blobs = 4;
  settings.eye_hole_probability = 0.5f;
  settings.brow_hole_probability = 0.5f;
  settings.spike_fraction = 0.01f;
  ArtefactRegions regions;
  regions.eyes = {{-15, 10, 45}, {15, 10, 45}};
  regions.brows = {{-15, 25, 40}, {15, 25, 40}};
  const int threads = omp_get_max_threads();
  const auto run = [&](int n_threads, std::uint64_t seed) {
    omp_set_num_threads(n_threads);
    RangeImage image = sphere_image();
    apply_artefacts(image, regions, settings, seed);
    return image;
  };
  const RangeImage one = run(1, 7), two = run(2, 7), again = run(threads, 7), other = run(2, 8);
  omp_set_num_threads(threads);
  EXPECT_EQ(one.valid, two.valid);
  EXPECT_EQ(one.depth, two.depth);
  EXPECT_EQ(one.valid, again.valid);
  EXPECT_EQ(one.depth, again.depth);
  EXPECT_NE(one.depth, other.depth);
  EXPECT_LT(count_valid(one), count_valid(sphere_image()));
}

TEST(SynthArtefacts, EyeAndBrowHoles) {
  ArtefactRegions regions;
  regions.eyes = {{-15, 10, 45}};
  regions.brows = {{15, 25, 40}};
  ArtefactSettings settings;
  RangeImage unchanged = sphere_image();
  apply_artefacts(unchanged, regions, settings, 1);  // probabilities 0: nothing happens
  EXPECT_EQ(unchanged.valid, sphere_image().valid);
  settings.eye_hole_probability = 1.0f;
  settings.brow_hole_probability = 1.0f;
  RangeImage image = sphere_image();
  apply_artefacts(image, regions, settings, 1);
  int removed = 0;
  for (int i = 0; i < image.width * image.height; ++i) {
    if (!sphere_image().valid[i]) continue;
    const Eigen::Vector3f p = image.point(i);
    const float eye = (p.head<2>() - regions.eyes[0].head<2>()).norm();
    const float bx = (p.x() - 15) / 12.5f, by = (p.y() - 25) / 4.0f;
    const bool in_brow = bx * bx + by * by <= 1.0f;
    if (eye <= 12.0f || in_brow) {
      EXPECT_FALSE(image.valid[i]) << p.transpose();
      ++removed;
    } else if (eye > 12.5f && bx * bx + by * by > 1.1f) {
      EXPECT_TRUE(image.valid[i]) << p.transpose();
    }
  }
  EXPECT_NEAR(removed * 0.64, M_PI * (144 + 12.5 * 4), 40.0);
}

TEST(SynthArtefacts, BlobsDropoutAndSpikes) {
  const RangeImage& clean = sphere_image();
  ArtefactSettings settings;
  settings.hole_blobs = 6;
  settings.hole_radius_mm = 4.0f;
  RangeImage blobs = clean;
  apply_artefacts(blobs, {}, settings, 3);
  const int lost = count_valid(clean) - count_valid(blobs);
  EXPECT_GT(lost, 0.2 * 6 * M_PI * 4 * 4 / 0.64);  // some blobs overlap or reach past the rim
  EXPECT_LT(lost, 1.2 * 6 * M_PI * 6 * 6 / 0.64);  // radius at most 1.5 x the mean

  settings = {};
  settings.grazing_cos = 0.3f;
  settings.grazing_dropout = 1.0f;
  RangeImage dropout = clean;
  apply_artefacts(dropout, {}, settings, 3);
  int grazing = 0;
  for (std::size_t i = 0; i < clean.valid.size(); ++i) {
    if (!clean.valid[i]) continue;
    const bool is_grazing = std::abs(clean.normal[i].dot(clean.direction[i])) < 0.3f;
    grazing += is_grazing;
    EXPECT_EQ(dropout.valid[i], is_grazing ? 0 : 1);
  }
  EXPECT_GT(grazing, 100);

  settings = {};
  settings.spike_fraction = 0.1f;
  settings.spike_mm = 15.0f;
  RangeImage spikes = clean;
  apply_artefacts(spikes, {}, settings, 3);
  int moved = 0, up = 0;
  for (std::size_t i = 0; i < clean.valid.size(); ++i) {
    if (!clean.valid[i]) continue;
    const float change = spikes.depth[i] - clean.depth[i];
    if (change == 0.0f) continue;
    ++moved;
    up += change < 0;
    EXPECT_GE(std::abs(change), 7.5f - 1e-3f);
    EXPECT_LE(std::abs(change), 15.0f + 1e-3f);
  }
  EXPECT_NEAR(moved, 0.1 * count_valid(clean), 0.015 * count_valid(clean));
  EXPECT_NEAR(up, 0.5 * moved, 0.08 * moved);
}

TEST(SynthArtefacts, HairOccludesTheForehead) {
  SceneMesh mesh = plane(-50, 50, -60, 60, 2.0f);
  const std::size_t skin_triangles = mesh.triangles.size();
  HairSettings hair;
  hair.coverage = 0.5f;
  add_hair(mesh, 60.0f, 40.0f, hair, 5);  // band y in [40, 60]
  ASSERT_EQ(mesh.surface.size(), mesh.triangles.size());
  ASSERT_GT(mesh.triangles.size(), skin_triangles);
  for (std::size_t t = 0; t < mesh.surface.size(); ++t) {
    EXPECT_EQ(mesh.surface[t], t < skin_triangles ? Surface::kSkin : Surface::kHair);
  }
  const RangeImage image = cast_range_image(mesh, CameraSettings{});
  int hair_hits = 0;
  for (int i = 0; i < image.width * image.height; ++i) {
    if (!image.valid[i]) continue;
    const Eigen::Vector3f p = image.point(i);
    if (std::abs(p.x()) > 48) continue;
    if (p.y() > 41 && p.y() < 59) {
      ASSERT_EQ(image.surface[i], Surface::kHair) << p.transpose();
      EXPECT_GE(p.z(), 0.5f - 1e-4f);  // in front of the skin
      EXPECT_LE(p.z(), hair.lift_mm + hair.roughness_mm + 1e-3f);
      ++hair_hits;
    } else if (p.y() < 39) {
      EXPECT_EQ(image.surface[i], Surface::kSkin);
      EXPECT_NEAR(p.z(), 0.0f, 1e-5f);
    }
  }
  EXPECT_GT(hair_hits, 2000);
}

TEST(SynthArtefacts, BeardRoughensBelowTheLine) {
  const SceneMesh flat = plane(-30, 30, -30, 30, 0.5f);
  SceneMesh mesh = flat, again = flat;
  add_beard(mesh, -10.0f, 1.5f, 9);
  add_beard(again, -10.0f, 1.5f, 9);
  EXPECT_EQ(mesh.vertices, again.vertices);
  double sum = 0;
  int below = 0;
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    const float z = mesh.vertices[i].z(), y = flat.vertices[i].y();
    EXPECT_EQ(mesh.vertices[i].head<2>(), flat.vertices[i].head<2>());
    if (y >= -10.0f) {
      EXPECT_EQ(z, 0.0f);
    }
    EXPECT_GE(z, 0.0f);
    EXPECT_LE(z, 1.5f);
    if (y < -14) sum += z, ++below;
  }
  EXPECT_GT(sum / below, 0.3);
}

TEST(SynthArtefacts, JitterIsSmallAndSmooth) {
  const SceneMesh grid = plane(-80, 80, -100, 100, 2.0f);
  std::vector<Eigen::Vector3f> moved = grid.vertices;
  add_jitter(moved, 1.0f, 11);
  std::vector<Eigen::Vector3f> again = grid.vertices;
  add_jitter(again, 1.0f, 11);
  EXPECT_EQ(moved, again);
  float largest = 0;
  for (std::size_t i = 0; i < moved.size(); ++i) {
    const Eigen::Vector3f d = moved[i] - grid.vertices[i];
    largest = std::max(largest, d.norm());
    if (i + 1 < moved.size() && (i + 1) % 81 != 0) {  // the next vertex of the row, 2 mm away
      EXPECT_LT((moved[i + 1] - grid.vertices[i + 1] - d).norm(), 0.2f);
    }
  }
  EXPECT_LE(largest, 1.0f + 1e-5f);
  EXPECT_GT(largest, 0.2f);
}

}  // namespace
}  // namespace mpuface::synth
