// libFuzzer target for the Bosphorus BNT reader: any input must give a scan or an mpuface::Error.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "io/readers.hpp"
#include "mpuface/error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    mpuface::io::read_bnt(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.bnt");
  } catch (const mpuface::Error&) {
  }
  return 0;
}
