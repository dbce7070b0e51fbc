// LZF decompression (Marc Lehmann's liblzf, the format of PCL's binary_compressed PCD data),
// bounds-checked: a damaged stream is an error naming the byte, never a read or write outside
// the buffers.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace mpuface::io {

// Decompresses `in` into exactly `expected` bytes. The stream is a sequence of
//   control byte c < 32:  a literal run, the next c + 1 bytes copied as they are;
//   control byte c >= 32: a back reference, length L = c >> 5 (when L is 7, the next byte is
//                         added to it), then the low byte of the offset: L + 2 bytes are copied
//                         from ((c & 31) << 8) + low + 1 bytes back in the output, byte by byte
//                         (so a copy may overlap what it writes).
// Throws Error(kParse) naming `name` and the byte (`in` starts at byte `base` of the file) when
// a run or a reference reaches past the input, before the start or past `expected`, or when
// the stream ends short of `expected`.
std::string lzf_decompress(std::string_view in, std::size_t expected, const std::string& name,
                           std::size_t base);

}  // namespace mpuface::io
