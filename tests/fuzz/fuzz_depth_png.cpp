// libFuzzer target for the depth-image reader (libpng decoding, the back-projection and the grid
// triangulation), with a Kinect-like camera: any input must either parse or throw mpuface::Error.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "io/readers.hpp"
#include "mpuface/error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const mpuface::CameraIntrinsics camera{525.0, 525.0, 3.5, 2.5, 0.5};
  try {
    mpuface::io::read_depth_png(std::string_view(reinterpret_cast<const char*>(data), size),
                                "fuzz.png", camera);
  } catch (const mpuface::Error&) {
  }
  return 0;
}
