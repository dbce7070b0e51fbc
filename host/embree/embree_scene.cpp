#include "embree/embree_scene.hpp"

#include <string>

#include "mpuface/error.hpp"

namespace mpuface::synth {

namespace {

const char* error_name(RTCError code) {
  switch (code) {
    case RTC_ERROR_NONE:
      return "RTC_ERROR_NONE";
    case RTC_ERROR_UNKNOWN:
      return "RTC_ERROR_UNKNOWN";
    case RTC_ERROR_INVALID_ARGUMENT:
      return "RTC_ERROR_INVALID_ARGUMENT";
    case RTC_ERROR_INVALID_OPERATION:
      return "RTC_ERROR_INVALID_OPERATION";
    case RTC_ERROR_OUT_OF_MEMORY:
      return "RTC_ERROR_OUT_OF_MEMORY";
    case RTC_ERROR_UNSUPPORTED_CPU:
      return "RTC_ERROR_UNSUPPORTED_CPU";
    case RTC_ERROR_CANCELLED:
      return "RTC_ERROR_CANCELLED";
  }
  return "unknown Embree error";
}

}  // namespace

std::shared_ptr<EmbreeDevice> EmbreeDevice::shared() {
  // Kept for the life of the process: a fresh device per scan would restart Embree's threads.
  static const std::shared_ptr<EmbreeDevice> device = std::make_shared<EmbreeDevice>();
  return device;
}

EmbreeDevice::EmbreeDevice() {
  device_ = rtcNewDevice(nullptr);
  if (device_ == nullptr) {
    throw Error(ErrorKind::kInternal, std::string("Embree: rtcNewDevice failed: ") +
                                          error_name(rtcGetDeviceError(nullptr)));
  }
  rtcSetDeviceErrorFunction(device_, &EmbreeDevice::on_error, this);
}

EmbreeDevice::~EmbreeDevice() {
  rtcReleaseDevice(device_);
}

void EmbreeDevice::on_error(void* self, RTCError /*code*/, const char* message) {
  auto* device = static_cast<EmbreeDevice*>(self);
  const std::lock_guard lock(device->mutex_);
  device->message_ = message != nullptr ? message : "";
}

void EmbreeDevice::check(const char* context) const {
  const RTCError code = rtcGetDeviceError(device_);
  if (code == RTC_ERROR_NONE) return;
  std::string message;
  {
    const std::lock_guard lock(mutex_);
    message.swap(message_);
  }
  throw Error(ErrorKind::kInternal, std::string(context) + ": Embree error " + error_name(code) +
                                        (message.empty() ? "" : " (" + message + ")"));
}

EmbreeScene::EmbreeScene(std::span<const Eigen::Vector3f> vertices,
                         std::span<const Triangle> triangles, const char* context)
    : device_(EmbreeDevice::shared()) {
  const std::size_t n = vertices.size();
  for (std::size_t i = 0; i < triangles.size(); ++i) {
    for (const std::uint32_t index : triangles[i]) {
      if (index >= n) {
        throw Error(ErrorKind::kInternal, std::string(context) + ": triangle " + std::to_string(i) +
                                              " references vertex " + std::to_string(index) +
                                              " of " + std::to_string(n));
      }
    }
  }
  scene_.reset(rtcNewScene(device_->get()));
  device_->check(context);
  // Scenes live for one scan or image: the Morton builder (~5x faster to build than the default
  // SAH builder, ~25% slower to trace) wins for tens of thousands of rays.
  rtcSetSceneBuildQuality(scene_.get(), RTC_BUILD_QUALITY_LOW);
  if (!triangles.empty()) {
    const std::unique_ptr<RTCGeometryTy, Release> geometry(
        rtcNewGeometry(device_->get(), RTC_GEOMETRY_TYPE_TRIANGLE));
    device_->check(context);
    rtcSetGeometryBuildQuality(geometry.get(), RTC_BUILD_QUALITY_LOW);
    auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(
        geometry.get(), RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), n));
    device_->check(context);
    auto* ib = static_cast<std::uint32_t*>(
        rtcSetNewGeometryBuffer(geometry.get(), RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                3 * sizeof(std::uint32_t), triangles.size()));
    device_->check(context);
    if (vb == nullptr || ib == nullptr) {
      throw Error(ErrorKind::kInternal, std::string(context) + ": Embree buffer allocation failed");
    }
    for (std::size_t i = 0; i < n; ++i) {
      for (int k = 0; k < 3; ++k) vb[3 * i + k] = vertices[i][k];
    }
    for (std::size_t i = 0; i < triangles.size(); ++i) {
      for (int k = 0; k < 3; ++k) ib[3 * i + k] = triangles[i][k];
    }
    rtcCommitGeometry(geometry.get());
    rtcAttachGeometry(scene_.get(), geometry.get());  // the scene keeps its own reference
    device_->check(context);
  }
  rtcCommitScene(scene_.get());
  device_->check(context);
}

void EmbreeScene::intersect(std::span<const Eigen::Vector3f> origins,
                            std::span<const Eigen::Vector3f> directions,
                            std::span<RayHit> hits) const {
  // One rtcIntersect1 per ray: on AVX2 it beat rtcIntersect16 and rtcIntersect1M by ~1.6x for
  // the scanner's coherent rows (8.6 vs 5.1 and 4.9 Mrays/s on one core).
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  for (std::size_t i = 0; i < origins.size(); ++i) {
    RTCRayHit rh{};
    rh.ray.org_x = origins[i].x();
    rh.ray.org_y = origins[i].y();
    rh.ray.org_z = origins[i].z();
    rh.ray.dir_x = directions[i].x();
    rh.ray.dir_y = directions[i].y();
    rh.ray.dir_z = directions[i].z();
    rh.ray.tnear = 0.0f;
    rh.ray.tfar = std::numeric_limits<float>::infinity();
    rh.ray.mask = ~0u;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(scene_.get(), &context, &rh);
    RayHit& out = hits[i];
    out = RayHit{};
    if (rh.hit.geomID != RTC_INVALID_GEOMETRY_ID) {
      out = RayHit{rh.hit.primID, rh.ray.tfar, rh.hit.u, rh.hit.v};
    }
  }
}

}  // namespace mpuface::synth
