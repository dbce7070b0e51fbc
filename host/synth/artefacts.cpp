// Scan artefacts (noise, dropout, holes, spikes) and geometry artefacts (hair, beard, jitter).
// Every random number is a counter-based hash of (seed, index, purpose), so results do not
// depend on the thread count or the order of evaluation.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <vector>

#include <Eigen/Geometry>

#include "embree/embree_scene.hpp"
#include "synth/hash_noise.hpp"
#include "synth/scanner.hpp"

namespace mpuface::synth {

namespace {

constexpr float kEyeHoleRadiusMm = 12.0f;
constexpr float kBrowHalfWidthMm = 12.5f, kBrowHalfHeightMm = 4.0f;  // 25 x 8 mm ellipse
constexpr float kHairStepMm = 1.0f;

enum Purpose : std::uint64_t {
  kNoiseA = 1,
  kNoiseB,
  kDropout,
  kBlobCentre,
  kBlobRadius,
  kEye,
  kBrow,
  kSpike,
  kSpikeSign,
  kSpikeSize,
  kHairStrand,
  kHairFine,
  kBeardFine,
  kBeardCoarse,
  kJitter,
};

// Clears the valid pixels within `radius_mm` (in the image plane, scaled by the scan's mm per
// pixel at the centre) of pixel `centre`.
void clear_disc(RangeImage& image, std::size_t centre, float radius_mm) {
  const int r0 = static_cast<int>(centre) / image.width,
            c0 = static_cast<int>(centre) % image.width;
  if (image.width < 2) return;  // no neighbour to measure the pixel size with
  const std::size_t other = c0 + 1 < image.width ? centre + 1 : centre - 1;
  const float t = image.depth[centre];
  const float mm_per_px =
      ((image.origin[other] + t * image.direction[other]) - image.point(centre)).head<2>().norm();
  if (!(mm_per_px > 0)) return;
  const float rpx = radius_mm / mm_per_px;
  const int reach = static_cast<int>(std::ceil(rpx));
  for (int r = std::max(0, r0 - reach); r <= std::min(image.height - 1, r0 + reach); ++r) {
    for (int c = std::max(0, c0 - reach); c <= std::min(image.width - 1, c0 + reach); ++c) {
      const float dr = static_cast<float>(r - r0), dc = static_cast<float>(c - c0);
      if (dr * dr + dc * dc <= rpx * rpx)
        image.valid[static_cast<std::size_t>(r) * image.width + c] = 0;
    }
  }
}

// An x/y ellipse around `centre` (scan space) where samples are lost.
struct Ellipse {
  Eigen::Vector2f centre;
  float ax, ay;
  bool contains(const Eigen::Vector3f& p) const {
    const float dx = (p.x() - centre.x()) / ax, dy = (p.y() - centre.y()) / ay;
    return dx * dx + dy * dy <= 1.0f;
  }
};

}  // namespace

void apply_artefacts(RangeImage& image, const ArtefactRegions& regions,
                     const ArtefactSettings& settings, std::uint64_t seed) {
  const int n = static_cast<int>(image.valid.size());
  // Eyes and eyebrows that become holes.
  std::vector<Ellipse> holes;
  for (std::size_t e = 0; e < regions.eyes.size(); ++e) {
    if (hash_uniform(seed, e, kEye) < settings.eye_hole_probability) {
      holes.push_back({regions.eyes[e].head<2>(), kEyeHoleRadiusMm, kEyeHoleRadiusMm});
    }
  }
  for (std::size_t e = 0; e < regions.brows.size(); ++e) {
    if (hash_uniform(seed, e, kBrow) < settings.brow_hole_probability) {
      holes.push_back({regions.brows[e].head<2>(), kBrowHalfWidthMm, kBrowHalfHeightMm});
    }
  }
  // Grazing-angle dropout and the eye/brow holes, on the clean hit points.
  if (settings.grazing_dropout > 0 || !holes.empty()) {
#pragma omp parallel for schedule(static)
    for (int i = 0; i < n; ++i) {
      if (!image.valid[i]) continue;
      const float cosine = std::abs(image.normal[i].dot(image.direction[i]));
      bool lost = cosine < settings.grazing_cos && settings.grazing_dropout > 0 &&
                  hash_uniform(seed, i, kDropout) < settings.grazing_dropout;
      for (std::size_t h = 0; h < holes.size() && !lost; ++h)
        lost = holes[h].contains(image.point(i));
      if (lost) image.valid[i] = 0;
    }
  }
  // Random blobs, centred on the surviving pixels.
  std::vector<std::size_t> candidates;
  if (settings.hole_blobs > 0) {
    for (int i = 0; i < n; ++i) {
      if (image.valid[i]) candidates.push_back(static_cast<std::size_t>(i));
    }
  }
  for (int b = 0; b < settings.hole_blobs && !candidates.empty(); ++b) {
    const auto pick =
        static_cast<std::size_t>(hash_uniform(seed, b, kBlobCentre) * candidates.size());
    const float radius =
        settings.hole_radius_mm * static_cast<float>(0.5 + hash_uniform(seed, b, kBlobRadius));
    clear_disc(image, candidates[std::min(pick, candidates.size() - 1)], radius);
  }
  // Range noise and spikes along the ray on the surviving samples.
  if (settings.noise_sigma_mm <= 0 && settings.spike_fraction <= 0) return;
#pragma omp parallel for schedule(static)
  for (int i = 0; i < n; ++i) {
    if (!image.valid[i]) continue;
    double offset = 0.0;
    if (settings.noise_sigma_mm > 0)
      offset = settings.noise_sigma_mm * hash_gaussian(seed, i, kNoiseA);
    if (settings.spike_fraction > 0 && hash_uniform(seed, i, kSpike) < settings.spike_fraction) {
      const double sign = hash_uniform(seed, i, kSpikeSign) < 0.5 ? -1.0 : 1.0;
      offset += sign * settings.spike_mm * (0.5 + 0.5 * hash_uniform(seed, i, kSpikeSize));
    }
    image.depth[i] = static_cast<float>(image.depth[i] + offset);
  }
}

void add_hair(SceneMesh& mesh, float forehead_top_y, float forehead_height,
              const HairSettings& settings, std::uint64_t seed) {
  if (!(settings.coverage > 0) || !(forehead_height > 0) || mesh.vertices.empty()) return;
  Eigen::Vector3f lo = mesh.vertices.front(), hi = lo;
  for (const Eigen::Vector3f& v : mesh.vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  // The band, and anything of the mesh above it (the scalp), up to the mesh's top.
  const float y_low = forehead_top_y - settings.coverage * forehead_height;
  const float y_high = std::max(forehead_top_y, hi.y());
  const int nx = static_cast<int>(std::ceil((hi.x() - lo.x()) / kHairStepMm)) + 1;
  const int ny = static_cast<int>(std::ceil((y_high - y_low) / kHairStepMm)) + 1;
  if (nx < 2 || ny < 2) return;
  // Skin height under every node, by casting the mesh from above.
  std::vector<Eigen::Vector3f> origins,
      directions(static_cast<std::size_t>(nx) * ny, Eigen::Vector3f(0, 0, -1));
  origins.reserve(directions.size());
  for (int r = 0; r < ny; ++r) {
    for (int c = 0; c < nx; ++c) {
      origins.emplace_back(lo.x() + c * kHairStepMm, y_high - r * kHairStepMm, hi.z() + 10.0f);
    }
  }
  std::vector<RayHit> hits(origins.size());
  {
    const EmbreeScene scene(mesh.vertices, mesh.triangles, "add_hair");
    scene.intersect(origins, directions, hits);
  }
  const float min_lift = 0.5f;
  std::vector<std::int64_t> index(origins.size(), -1);
  const std::size_t base = mesh.vertices.size();
  for (std::size_t i = 0; i < origins.size(); ++i) {
    if (!hits[i].hit()) continue;
    const double x = origins[i].x(), y = origins[i].y();
    const double bump = 0.6 * hash_value_noise(x, y, 1.2, 6.0, seed, kHairStrand) +
                        0.4 * hash_value_noise(x, y, 0.7, 0.7, seed, kHairFine);
    const float lift = std::max(
        min_lift, settings.lift_mm + settings.roughness_mm * static_cast<float>(2 * bump - 1));
    index[i] = static_cast<std::int64_t>(mesh.vertices.size() - base);
    mesh.vertices.push_back(origins[i] + (hits[i].t - lift) * directions[i]);
  }
  if (mesh.surface.empty()) mesh.surface.assign(mesh.triangles.size(), Surface::kSkin);
  const auto add = [&](std::int64_t a, std::int64_t b, std::int64_t c) {
    mesh.triangles.push_back({static_cast<std::uint32_t>(base + a),
                              static_cast<std::uint32_t>(base + b),
                              static_cast<std::uint32_t>(base + c)});
    mesh.surface.push_back(Surface::kHair);
  };
  // Row r is at the top, column c at the left: (top-left, bottom-left, bottom-right) is
  // counter-clockwise seen from +z.
  for (int r = 0; r + 1 < ny; ++r) {
    for (int c = 0; c + 1 < nx; ++c) {
      const std::size_t tl = static_cast<std::size_t>(r) * nx + c, bl = tl + nx;
      const std::int64_t a = index[tl], b = index[bl], d = index[bl + 1], e = index[tl + 1];
      if (a >= 0 && b >= 0 && d >= 0) add(a, b, d);
      if (a >= 0 && d >= 0 && e >= 0) add(a, d, e);
    }
  }
}

void add_beard(SceneMesh& mesh, float below_y, float amplitude_mm, std::uint64_t seed) {
  if (!(amplitude_mm > 0)) return;
  std::vector<std::uint8_t> skin(mesh.vertices.size(), 1);
  for (std::size_t t = 0; t < mesh.surface.size() && t < mesh.triangles.size(); ++t) {
    if (mesh.surface[t] != Surface::kSkin) {
      for (const std::uint32_t v : mesh.triangles[t]) skin[v] = 0;
    }
  }
  const float fade_mm = 3.0f;  // the beard grows in over a few mm below its edge
  const int n = static_cast<int>(mesh.vertices.size());
#pragma omp parallel for schedule(static)
  for (int i = 0; i < n; ++i) {
    Eigen::Vector3f& v = mesh.vertices[i];
    if (!skin[i] || !(v.y() < below_y)) continue;
    const double bump = 0.6 * hash_value_noise(v.x(), v.y(), 0.6, 0.6, seed, kBeardFine) +
                        0.4 * hash_value_noise(v.x(), v.y(), 1.8, 1.8, seed, kBeardCoarse);
    const float weight = std::min(1.0f, (below_y - v.y()) / fade_mm);
    v.z() += amplitude_mm * weight * static_cast<float>(bump);
  }
}

void add_jitter(std::vector<Eigen::Vector3f>& vertices, float amplitude_mm, std::uint64_t seed) {
  if (!(amplitude_mm > 0)) return;
  // Three plane waves of wavelength 80-160 mm, each moving along a random direction by up to
  // amplitude / 3, so that the displacement never exceeds the amplitude.
  constexpr int kWaves = 3;
  Eigen::Vector3d wave[kWaves], along[kWaves];
  double phase[kWaves];
  for (int k = 0; k < kWaves; ++k) {
    Eigen::Vector3d g1, g2;
    for (int a = 0; a < 3; ++a) {
      g1[a] = hash_gaussian(seed, 6 * k + a, kJitter);
      g2[a] = hash_gaussian(seed, 6 * k + 3 + a, kJitter);
    }
    const double wavelength = 80.0 + 80.0 * hash_uniform(seed, k, kJitter + 1);
    wave[k] = g1.normalized() * (2.0 * std::numbers::pi / wavelength);
    along[k] = g2.normalized() * (amplitude_mm / kWaves);
    phase[k] = 2.0 * std::numbers::pi * hash_uniform(seed, k, kJitter + 2);
  }
  const int n = static_cast<int>(vertices.size());
#pragma omp parallel for schedule(static)
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d p = vertices[i].cast<double>();
    Eigen::Vector3d d = Eigen::Vector3d::Zero();
    for (int k = 0; k < kWaves; ++k) d += std::sin(wave[k].dot(p) + phase[k]) * along[k];
    vertices[i] += d.cast<float>();
  }
}

}  // namespace mpuface::synth
