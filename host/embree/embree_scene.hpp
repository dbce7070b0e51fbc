// Small RAII wrappers around Embree 3 (device and a static triangle scene), shared by the
// virtual scanner and the renderer. Embree errors become Error(kInternal) with context.
#pragma once

#include <cstdint>
#include <limits>
#include <memory>
#include <mutex>
#include <span>
#include <string>

#include <embree3/rtcore.h>
#include <Eigen/Core>

#include "mpuface/scan.hpp"

namespace mpuface::synth {

// One process-wide Embree device (creating a device costs far more than a scan of a face).
class EmbreeDevice {
 public:
  static std::shared_ptr<EmbreeDevice> shared();
  EmbreeDevice();
  ~EmbreeDevice();
  EmbreeDevice(const EmbreeDevice&) = delete;
  EmbreeDevice& operator=(const EmbreeDevice&) = delete;
  RTCDevice get() const { return device_; }
  // Throws Error(kInternal) naming `context`, the error code and Embree's last message when
  // the device has a pending error.
  void check(const char* context) const;

 private:
  static void on_error(void* self, RTCError code, const char* message);
  RTCDevice device_ = nullptr;
  mutable std::mutex mutex_;
  mutable std::string message_;  // Embree's last message, guarded by mutex_
};

// What one ray hit: triangle index (kMiss for none), distance and Embree's barycentrics
// (point = (1 - u - v) v0 + u v1 + v v2).
struct RayHit {
  static constexpr std::uint32_t kMiss = std::numeric_limits<std::uint32_t>::max();
  std::uint32_t triangle = kMiss;
  float t = 0.0f, u = 0.0f, v = 0.0f;
  bool hit() const { return triangle != kMiss; }
};

// A committed, static scene of one triangle mesh. Indices are checked against the vertices.
class EmbreeScene {
 public:
  EmbreeScene(std::span<const Eigen::Vector3f> vertices, std::span<const Triangle> triangles,
              const char* context);
  EmbreeScene(const EmbreeScene&) = delete;
  EmbreeScene& operator=(const EmbreeScene&) = delete;

  // Casts one ray per origin (tnear 0, tfar infinity) into hits; thread-safe.
  void intersect(std::span<const Eigen::Vector3f> origins,
                 std::span<const Eigen::Vector3f> directions, std::span<RayHit> hits) const;

 private:
  struct Release {
    void operator()(RTCScene scene) const { rtcReleaseScene(scene); }
    void operator()(RTCGeometry geometry) const { rtcReleaseGeometry(geometry); }
  };
  std::shared_ptr<EmbreeDevice> device_;
  std::unique_ptr<RTCSceneTy, Release> scene_;
};

}  // namespace mpuface::synth
