// libFuzzer target for the PCD reader (ascii, binary and binary_compressed with its LZF stream):
// any input must either parse into a valid scan or throw mpuface::Error.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "io/readers.hpp"
#include "mpuface/error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    mpuface::io::read_pcd(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.pcd");
  } catch (const mpuface::Error&) {
  }
  return 0;
}
