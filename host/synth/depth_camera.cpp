// Depth-camera errors on a range image in the camera frame (depth_camera.hpp): occlusion
// shadows, multipath, lateral smoothing, flying pixels, dark surfaces, then noise and
// quantisation. Random numbers are hashes of (seed, pixel, purpose): any thread count gives
// the same image.
#include "synth/depth_camera.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "embree/embree_scene.hpp"
#include "synth/hash_noise.hpp"

namespace mpuface::synth {

namespace {

enum Purpose : std::uint64_t { kFly = 1, kFlyMix, kDark, kNoise };

using ZBuffer = std::vector<float>;  // depth z a pixel, 0 where there is no hit

ZBuffer z_buffer(const RangeImage& image) {
  ZBuffer z(image.valid.size(), 0.0f);
  for (std::size_t i = 0; i < z.size(); ++i) {
    if (image.valid[i]) z[i] = pixel_z(image, i);
  }
  return z;
}

void set_z(RangeImage& image, std::size_t i, double z) {
  image.depth[i] = static_cast<float>(z / -static_cast<double>(image.direction[i].z()));
}

// Points that the second view at (baseline, 0, 0) does not see: a ray from the point towards it
// hits something first.
std::vector<std::uint8_t> shadow_mask(const RangeImage& image, const SceneMesh& scene,
                                      float baseline_mm) {
  std::vector<std::uint8_t> shadow(image.valid.size(), 0);
  if (!(baseline_mm != 0) || scene.triangles.empty()) return shadow;
  const EmbreeScene embree(scene.vertices, scene.triangles, "depth camera shadows");
  const Eigen::Vector3f eye(baseline_mm, 0, 0);
  constexpr float kLift = 0.5f;  // start off the surface, so that it does not hit itself
#pragma omp parallel for schedule(dynamic, 4)
  for (int r = 0; r < image.height; ++r) {
    std::vector<Eigen::Vector3f> origins, directions;
    std::vector<float> reach;
    std::vector<std::size_t> pixels;
    for (int c = 0; c < image.width; ++c) {
      const std::size_t i = static_cast<std::size_t>(r) * image.width + c;
      if (!image.valid[i]) continue;
      const Eigen::Vector3f p = image.point(static_cast<int>(i));
      const Eigen::Vector3f d = (eye - p).normalized();
      origins.push_back(p + kLift * d);
      directions.push_back(d);
      reach.push_back((eye - p).norm() - kLift);
      pixels.push_back(i);
    }
    std::vector<RayHit> hits(origins.size());
    embree.intersect(origins, directions, hits);
    for (std::size_t k = 0; k < hits.size(); ++k) {
      if (hits[k].hit() && hits[k].t < reach[k]) shadow[pixels[k]] = 1;
    }
  }
  return shadow;
}

// Depth too long on concave parts: by gain x how far the pixel lies behind the mean of its
// neighbourhood on the same surface (within 30 mm), up to max_mm.
ZBuffer multipath(const RangeImage& image, const ZBuffer& z, const DepthCameraSettings& s) {
  ZBuffer out = z;
  if (!(s.multipath_gain > 0) || !(s.multipath_max_mm > 0)) return out;
  const int reach = std::max(1, static_cast<int>(std::ceil(s.multipath_radius_px)));
  const float r2 = s.multipath_radius_px * s.multipath_radius_px;
#pragma omp parallel for schedule(static)
  for (int r = 0; r < image.height; ++r) {
    for (int c = 0; c < image.width; ++c) {
      const std::size_t i = static_cast<std::size_t>(r) * image.width + c;
      if (!(z[i] > 0)) continue;
      double sum = 0;
      int count = 0;
      for (int dr = -reach; dr <= reach; ++dr) {
        for (int dc = -reach; dc <= reach; ++dc) {
          const int rr = r + dr, cc = c + dc;
          if (rr < 0 || cc < 0 || rr >= image.height || cc >= image.width) continue;
          if (static_cast<float>(dr * dr + dc * dc) > r2) continue;
          const float zj = z[static_cast<std::size_t>(rr) * image.width + cc];
          if (zj > 0 && std::fabs(zj - z[i]) < 30.0f) {
            sum += zj;
            ++count;
          }
        }
      }
      const float concave = count > 0 ? z[i] - static_cast<float>(sum / count) : 0.0f;
      if (concave > 0) out[i] += std::min(s.multipath_max_mm, s.multipath_gain * concave);
    }
  }
  return out;
}

// Edge-preserving Gaussian smoothing: neighbours within edge_mm in depth only.
ZBuffer smooth(const RangeImage& image, const ZBuffer& z, float sigma_px, float edge_mm) {
  if (!(sigma_px > 0)) return z;
  ZBuffer out = z;
  const int reach = static_cast<int>(std::ceil(2.5f * sigma_px));
  std::vector<float> kernel(static_cast<std::size_t>(reach) + 1);
  for (int k = 0; k <= reach; ++k) kernel[k] = std::exp(-0.5f * k * k / (sigma_px * sigma_px));
#pragma omp parallel for schedule(static)
  for (int r = 0; r < image.height; ++r) {
    for (int c = 0; c < image.width; ++c) {
      const std::size_t i = static_cast<std::size_t>(r) * image.width + c;
      if (!(z[i] > 0)) continue;
      double sum = 0, weight = 0;
      for (int dr = -reach; dr <= reach; ++dr) {
        for (int dc = -reach; dc <= reach; ++dc) {
          const int rr = r + dr, cc = c + dc;
          if (rr < 0 || cc < 0 || rr >= image.height || cc >= image.width) continue;
          const float zj = z[static_cast<std::size_t>(rr) * image.width + cc];
          if (!(zj > 0) || std::fabs(zj - z[i]) > edge_mm) continue;
          const double w = static_cast<double>(kernel[std::abs(dr)]) * kernel[std::abs(dc)];
          sum += w * zj;
          weight += w;
        }
      }
      out[i] = static_cast<float>(sum / weight);
    }
  }
  return out;
}

// A pixel beside a depth jump (its 4-neighbour farthest from it in depth) mixes the two
// surfaces: z + alpha (z_neighbour - z), alpha uniform in 0.1..0.9.
ZBuffer flying_pixels(const RangeImage& image, const ZBuffer& z, const DepthCameraSettings& s,
                      std::uint64_t seed) {
  ZBuffer out = z;
  if (!(s.flying_probability > 0)) return out;
  const int w = image.width, h = image.height;
#pragma omp parallel for schedule(static)
  for (int r = 0; r < h; ++r) {
    for (int c = 0; c < w; ++c) {
      const std::size_t i = static_cast<std::size_t>(r) * w + c;
      if (!(z[i] > 0)) continue;
      float jump = 0;
      const int near[4][2] = {{r - 1, c}, {r + 1, c}, {r, c - 1}, {r, c + 1}};
      for (const auto& [rr, cc] : near) {
        if (rr < 0 || cc < 0 || rr >= h || cc >= w) continue;
        const float zj = z[static_cast<std::size_t>(rr) * w + cc];
        if (zj > 0 && std::fabs(zj - z[i]) > std::fabs(jump)) jump = zj - z[i];
      }
      if (std::fabs(jump) <= s.flying_jump_mm) continue;
      if (hash_uniform(seed, i, kFly) >= s.flying_probability) continue;
      out[i] = z[i] + static_cast<float>(0.1 + 0.8 * hash_uniform(seed, i, kFlyMix)) * jump;
    }
  }
  return out;
}

float dropout(Surface surface, const DepthCameraSettings& s, DarkSurfaces dark) {
  if (surface == Surface::kHair) return s.hair_dropout + (dark.hair ? s.dark_hair_dropout : 0.0f);
  if (surface == Surface::kCloth && dark.clothes) return s.dark_clothes_dropout;
  return 0.0f;
}

}  // namespace

void apply_depth_geometry(RangeImage& image, const SceneMesh& scene,
                          const DepthCameraSettings& settings, DarkSurfaces dark,
                          std::uint64_t seed) {
  const std::vector<std::uint8_t> shadow = shadow_mask(image, scene, settings.baseline_mm);
  ZBuffer z = z_buffer(image);
  z = multipath(image, z, settings);
  z = smooth(image, z, settings.smoothing_px, settings.smoothing_edge_mm);
  z = flying_pixels(image, z, settings, seed);
  const int n = static_cast<int>(image.valid.size());
#pragma omp parallel for schedule(static)
  for (int i = 0; i < n; ++i) {
    if (!image.valid[i]) continue;
    set_z(image, static_cast<std::size_t>(i), z[i]);
    const float lost = dropout(image.surface[i], settings, dark);
    if (shadow[i] || (lost > 0 && hash_uniform(seed, i, kDark) < lost)) image.valid[i] = 0;
  }
}

void apply_depth_noise(RangeImage& image, const DepthCameraSettings& s, std::uint64_t seed) {
  const int n = static_cast<int>(image.valid.size());
#pragma omp parallel for schedule(static)
  for (int i = 0; i < n; ++i) {
    if (!image.valid[i]) continue;
    double z = pixel_z(image, static_cast<std::size_t>(i));
    if (s.noise_mm > 0) {
      const double sigma = s.noise_mm * std::pow(z / 1000.0, s.noise_exponent);
      z += sigma * hash_gaussian(seed, static_cast<std::uint64_t>(i), kNoise);
    }
    if (s.disparity_step > 0 && z > 0) {
      const double k = s.disparity_step;  // disparity 1 / (k z) in steps of 1
      z = 1.0 / (k * std::max(1.0, std::round(1.0 / (k * z))));
    }
    if (s.depth_step_mm > 0) z = std::max(1.0, std::round(z / s.depth_step_mm)) * s.depth_step_mm;
    if (z > 0) set_z(image, static_cast<std::size_t>(i), z);
  }
}

}  // namespace mpuface::synth
