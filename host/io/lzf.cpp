#include "lzf.hpp"

#include <cstring>

#include "mpuface/error.hpp"

namespace mpuface::io {

std::string lzf_decompress(std::string_view in, std::size_t expected, const std::string& name,
                           std::size_t base) {
  std::string out(expected, '\0');
  std::size_t ip = 0;
  std::size_t op = 0;
  const auto fail = [&](std::size_t at, const std::string& what) {
    throw_parse_at_byte(name, base + at, "LZF data: " + what);
  };
  while (ip < in.size()) {
    const std::size_t at = ip;
    const auto ctrl = static_cast<unsigned char>(in[ip++]);
    if (ctrl < 32) {
      const std::size_t run = ctrl + 1u;
      if (run > in.size() - ip) {
        fail(at, "a literal run of " + std::to_string(run) + " bytes reaches past the end of " +
                     "the compressed data");
      }
      if (run > expected - op) {
        fail(at, "a literal run of " + std::to_string(run) + " bytes overflows the " +
                     std::to_string(expected) + " uncompressed bytes");
      }
      std::memcpy(out.data() + op, in.data() + ip, run);
      ip += run;
      op += run;
      continue;
    }
    std::size_t length = ctrl >> 5;
    if (length == 7) {
      if (ip >= in.size()) fail(at, "a back reference lacks its length byte");
      length += static_cast<unsigned char>(in[ip++]);
    }
    if (ip >= in.size()) fail(at, "a back reference lacks its offset byte");
    const std::size_t distance =
        ((static_cast<std::size_t>(ctrl & 31u) << 8) | static_cast<unsigned char>(in[ip++])) + 1;
    length += 2;
    if (distance > op) {
      fail(at, "a back reference " + std::to_string(distance) + " bytes back reaches before " +
                   "the start (" + std::to_string(op) + " bytes written)");
    }
    if (length > expected - op) {
      fail(at, "a back reference of " + std::to_string(length) + " bytes overflows the " +
                   std::to_string(expected) + " uncompressed bytes");
    }
    // Byte by byte: the source may overlap the bytes being written (a run of a repeated pattern).
    for (std::size_t k = 0; k < length; ++k, ++op) out[op] = out[op - distance];
  }
  if (op != expected) {
    throw_parse_at_byte(name, base + in.size(),
                        "LZF data: " + std::to_string(op) + " bytes decompressed, the header " +
                            "says " + std::to_string(expected));
  }
  return out;
}

}  // namespace mpuface::io
