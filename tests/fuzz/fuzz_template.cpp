// libFuzzer target for the template format: any input must either parse or throw mpuface::Error.
// The input is tried as it is, and once more with its payload length and CRC rewritten to match,
// so that the fuzzer also reaches the payload checks behind the CRC.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "bake/template.hpp"
#include "mpuface/error.hpp"

namespace {

void try_parse(std::string_view bytes) {
  try {
    const mpuface::Template t = mpuface::deserialize_template(bytes, "fuzz.mpt");
    // What parses must serialise back to the same bytes; an older version's conversion, to
    // bytes that read back as themselves.
    const std::string now = mpuface::serialize_template(t);
    if (mpuface::template_format_version(bytes) == mpuface::kTemplateFormatVersion) {
      if (now != bytes) __builtin_trap();
    } else {
      // Converted bytes must read back (a throw here is a bug, not a bad input) as themselves.
      try {
        if (mpuface::serialize_template(mpuface::deserialize_template(now, "fuzz.mpt")) != now) {
          __builtin_trap();
        }
      } catch (const mpuface::Error&) {
        __builtin_trap();
      }
    }
  } catch (const mpuface::Error&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  try_parse(bytes);
  if (size >= 20) {
    std::string sealed(bytes);
    const std::uint64_t length = size - 20;
    for (int i = 0; i < 8; ++i) sealed[8 + i] = static_cast<char>(length >> (8 * i));
    const std::uint32_t crc = mpuface::crc32(std::string_view(sealed).substr(20));
    for (int i = 0; i < 4; ++i) sealed[16 + i] = static_cast<char>(crc >> (8 * i));
    try_parse(sealed);
  }
  return 0;
}
