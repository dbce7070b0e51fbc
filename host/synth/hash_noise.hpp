// Counter-based random numbers for per-pixel and per-vertex artefacts: every number is a hash of
// (seed, index, purpose), so results do not depend on the thread count or the order of
// evaluation. (Shared by artefacts.cpp, the depth cameras and the head scene.)
#pragma once

#include <cmath>
#include <cstdint>
#include <numbers>

namespace mpuface::synth {

inline std::uint64_t hash_mix(std::uint64_t x) {  // splitmix64 finaliser
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

// Uniform in [0, 1).
inline double hash_uniform(std::uint64_t seed, std::uint64_t index, std::uint64_t purpose) {
  const std::uint64_t h =
      hash_mix(hash_mix(hash_mix(seed) ^ index) ^ (purpose * 0xd1b54a32d192ed03ull));
  return static_cast<double>(h >> 11) * 0x1.0p-53;
}

inline double hash_gaussian(std::uint64_t seed, std::uint64_t index, std::uint64_t purpose) {
  const double u1 = 1.0 - hash_uniform(seed, index, purpose);  // (0, 1]
  const double u2 = hash_uniform(seed, index, purpose + 1000);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

// Smooth value noise in [0, 1] over a lattice with cells sx x sy.
inline double hash_value_noise(double x, double y, double sx, double sy, std::uint64_t seed,
                               std::uint64_t purpose) {
  const double fx = x / sx, fy = y / sy;
  const double ix = std::floor(fx), iy = std::floor(fy);
  const auto node = [&](double cx, double cy) {
    const auto key = (static_cast<std::uint64_t>(static_cast<std::int64_t>(cx)) << 32) ^
                     static_cast<std::uint64_t>(static_cast<std::int64_t>(cy) & 0xffffffff);
    return hash_uniform(seed, key, purpose);
  };
  const auto smooth = [](double t) { return t * t * (3.0 - 2.0 * t); };
  const double tx = smooth(fx - ix), ty = smooth(fy - iy);
  const double top = node(ix, iy) * (1 - tx) + node(ix + 1, iy) * tx;
  const double bottom = node(ix, iy + 1) * (1 - tx) + node(ix + 1, iy + 1) * tx;
  return top * (1 - ty) + bottom * ty;
}

}  // namespace mpuface::synth
